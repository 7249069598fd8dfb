//! Files in and out: the model files of the inputs, and the update of an
//! output folder, all-or-nothing, under an exclusive lock.
//!
//! Over 600 lines because the guarantee below is one argument (the lock,
//! the names of temporaries and backups, the order of renames, the undo)
//! that is checked by reading it in one place.
//!
//! **Inputs.** Only regular files (or symbolic links to them) are model
//! files: a FIFO, socket or device named `*.toml` is refused with an error
//! naming it before anything opens it (opening a FIFO for reading blocks
//! until a writer appears). A file swapped for a FIFO between that check and
//! the read is not caught.
//!
//! **Lock.** [`OutputLock::acquire`] creates `<out>/.modelc.lock` with
//! `create_new` and writes the holder's pid into it; it is removed when the
//! lock is dropped. A second writer fails fast (no waiting) with a message
//! naming the holder's pid. A lock whose process is gone (on Linux:
//! `/proc/<pid>` absent) is taken over, under a short-lived second lock
//! (`.modelc.lock.takeover`) so that two takers cannot both win; elsewhere,
//! or when `/proc` is not mounted, a lock is never taken over automatically
//! and the message says which file to remove.
//!
//! **Update.** [`commit`] writes the files that changed (an unchanged file is
//! not touched, so its mtime stays) and removes the files it is asked to:
//! 1. every changed file is staged next to its target as
//!    `.<name>.<pid>.<counter>.tmp`, written in full and synced;
//! 2. only then are they renamed into place: other files first, the crate
//!    root (`src/lib.rs`) after them, removals last. Each replaced file is
//!    first hard-linked to `.<name>.<pid>.<counter>.bak` and each removed file
//!    renamed to such a name;
//! 3. on any error, everything done is undone in reverse order (backups
//!    renamed back, so restored files keep their bytes and their mtime; new
//!    files removed) and every temporary is deleted; on success the backups
//!    are deleted.
//!
//! Each rename is atomic, a set of renames is not. What a concurrent reader
//! can see at worst is the old crate root with some module files already new
//! (each file whole), or the new crate root with files it no longer declares
//! still present; the crate root never declares a module whose file is
//! missing (if it did not before). A crash (power loss, `SIGKILL`) can leave
//! that mixed state and the dot files behind; the next run (holding the
//! lock) deletes such leftovers, and [`survey`] reports them.

use crate::generate::{GenError, GeneratedFile};
use std::io::{Read, Write};
use std::path::{Component, Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, SystemTime};

fn io(path: &Path, what: &str, e: std::io::Error) -> GenError {
    GenError::Io(format!("error: {}: {what}: {e}", path.display()))
}

// ---------------------------------------------------------------- inputs

/// What kind of non-regular file `t` is, for messages.
fn kind(t: std::fs::FileType) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_fifo() {
            return "a FIFO";
        }
        if t.is_socket() {
            return "a socket";
        }
        if t.is_block_device() || t.is_char_device() {
            return "a device";
        }
    }
    if t.is_dir() {
        "a directory"
    } else {
        "not a regular file"
    }
}

fn not_regular(p: &Path, t: std::fs::FileType) -> GenError {
    GenError::Io(format!(
        "error: {}: is {}, not a regular file\n  = help: a model file must be a regular file (or a link to one); it is not opened",
        p.display(),
        kind(t)
    ))
}

/// A model file given or found must be a regular file (links followed):
/// an error naming it otherwise, before anything opens it.
pub fn regular(p: &Path) -> Result<(), GenError> {
    let m = std::fs::metadata(p).map_err(|e| io(p, "cannot read", e))?;
    if m.is_file() {
        Ok(())
    } else {
        Err(not_regular(p, m.file_type()))
    }
}

/// The model files of a directory (`*.toml`), sorted by name. Anything named
/// `*.toml` that is not a regular file is an error naming it.
pub fn model_files_in(dir: &Path) -> Result<Vec<PathBuf>, GenError> {
    let rd = std::fs::read_dir(dir).map_err(|e| io(dir, "cannot read the folder", e))?;
    let mut v = Vec::new();
    for e in rd {
        let p = e.map_err(|e| io(dir, "cannot read the folder", e))?.path();
        if p.extension().is_some_and(|x| x == "toml") {
            regular(&p)?;
            v.push(p);
        }
    }
    v.sort();
    Ok(v)
}

/// Expand folders into their model files; keep files as given (after
/// checking that they are regular files).
pub fn expand_inputs(inputs: &[PathBuf]) -> Result<Vec<PathBuf>, GenError> {
    let mut out = Vec::new();
    for i in inputs {
        let m = std::fs::metadata(i).map_err(|e| io(i, "cannot read", e))?;
        if m.is_dir() {
            out.extend(model_files_in(i)?);
        } else if m.is_file() {
            out.push(i.clone());
        } else {
            return Err(not_regular(i, m.file_type()));
        }
    }
    Ok(out)
}

// ---------------------------------------------------------------- lock

/// The lock file's name inside the output folder.
pub const LOCK_FILE: &str = ".modelc.lock";
const TAKEOVER: &str = ".modelc.lock.takeover";
/// An empty lock file (its holder had not written its pid yet) older than
/// this is a leftover of a crash between creating and writing it.
const EMPTY_LOCK_GRACE: Duration = Duration::from_secs(10);

/// Who holds the lock of an output folder.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Holder {
    /// Nobody: no lock file.
    Free,
    /// A live process (or one whose liveness cannot be told).
    Alive(Option<u32>),
    /// A process that is gone: the lock file is a leftover.
    Dead(Option<u32>),
}

/// Whether process `pid` runs: `None` when that cannot be told.
fn alive(pid: u32) -> Option<bool> {
    if pid == std::process::id() {
        return Some(true);
    }
    if cfg!(target_os = "linux") && Path::new("/proc/self").exists() {
        Some(Path::new("/proc").join(pid.to_string()).exists())
    } else {
        None
    }
}

fn holder_of(file: &Path) -> Holder {
    let Ok(text) = std::fs::read_to_string(file) else {
        return Holder::Free;
    };
    match text.trim().parse::<u32>() {
        Ok(pid) => match alive(pid) {
            Some(false) => Holder::Dead(Some(pid)),
            _ => Holder::Alive(Some(pid)),
        },
        Err(_) => {
            let age = std::fs::metadata(file)
                .and_then(|m| m.modified())
                .ok()
                .and_then(|t| SystemTime::now().duration_since(t).ok());
            if age.is_some_and(|a| a > EMPTY_LOCK_GRACE) {
                Holder::Dead(None)
            } else {
                Holder::Alive(None)
            }
        }
    }
}

/// Who holds the lock of `dir` (for `--check`, which reads without locking).
pub fn lock_holder(dir: &Path) -> Holder {
    holder_of(&dir.join(LOCK_FILE))
}

/// The message for a folder another process is writing.
pub fn busy_message(dir: &Path, pid: Option<u32>) -> String {
    let who = pid.map(|p| format!(" (pid {p})")).unwrap_or_default();
    format!(
        "error: another modelc generate is writing `{}`{who}; retry when it finishes\n  \
         = note: if no modelc is running, remove `{}`",
        dir.display(),
        dir.join(LOCK_FILE).display()
    )
}

/// The exclusive right to write an output folder; released on drop.
#[derive(Debug)]
pub struct OutputLock {
    dir: PathBuf,
    file: PathBuf,
    created_dir: bool,
}

impl OutputLock {
    /// Create `dir` if needed and lock it, failing fast if another live
    /// process holds it; a dead holder's lock is taken over.
    pub fn acquire(dir: &Path) -> Result<OutputLock, GenError> {
        let created_dir = !dir.exists();
        std::fs::create_dir_all(dir).map_err(|e| io(dir, "cannot create the output folder", e))?;
        let file = dir.join(LOCK_FILE);
        let pid = std::process::id();
        let mut last = Holder::Free;
        for _ in 0..4 {
            match std::fs::OpenOptions::new().write(true).create_new(true).open(&file) {
                Ok(mut f) => {
                    if let Err(e) = writeln!(f, "{pid}").and_then(|_| f.sync_all()) {
                        let _ = std::fs::remove_file(&file);
                        return Err(io(&file, "cannot write the lock file", e));
                    }
                    return Ok(OutputLock {
                        dir: dir.to_path_buf(),
                        file,
                        created_dir,
                    });
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {}
                Err(e) => return Err(io(&file, "cannot create the lock file", e)),
            }
            last = holder_of(&file);
            match last {
                Holder::Free => {}
                Holder::Alive(p) => return Err(GenError::Io(busy_message(dir, p))),
                Holder::Dead(p) => take_over(dir, &file, p)?,
            }
        }
        let pid = match last {
            Holder::Alive(p) | Holder::Dead(p) => p,
            Holder::Free => None,
        };
        Err(GenError::Io(busy_message(dir, pid)))
    }

    /// The locked folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }
}

impl Drop for OutputLock {
    fn drop(&mut self) {
        let ours =
            std::fs::read_to_string(&self.file).is_ok_and(|t| t.trim().parse::<u32>().ok() == Some(std::process::id()));
        if ours {
            let _ = std::fs::remove_file(&self.file);
        }
        if self.created_dir {
            // a failed first run leaves no empty folder behind (fails unless empty)
            let _ = std::fs::remove_dir(&self.dir);
        }
    }
}

/// Remove the lock file of a dead holder, under the takeover lock: another
/// taker re-reads the lock after us and finds the new, live holder.
fn take_over(dir: &Path, file: &Path, dead: Option<u32>) -> Result<(), GenError> {
    let guard = dir.join(TAKEOVER);
    match std::fs::OpenOptions::new().write(true).create_new(true).open(&guard) {
        Ok(mut f) => {
            let _ = writeln!(f, "{}", std::process::id());
        }
        Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
            if let Holder::Dead(_) = holder_of(&guard) {
                // a taker that died inside its few instructions: the next attempt may take over
                let _ = std::fs::remove_file(&guard);
                return Ok(());
            }
            return Err(GenError::Io(busy_message(dir, None)));
        }
        Err(e) => return Err(io(&guard, "cannot create", e)),
    }
    let still = holder_of(file) == Holder::Dead(dead);
    let r = if still {
        match std::fs::remove_file(file) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(io(file, "cannot remove the stale lock", e)),
            _ => Ok(()),
        }
    } else {
        Ok(())
    };
    let _ = std::fs::remove_file(&guard);
    r
}

// ---------------------------------------------------------------- names

static COUNTER: AtomicU64 = AtomicU64::new(0);

/// A fresh sibling of `target`: `.<name>.<pid>.<counter>.<suffix>`, the
/// name cut to 64 bytes so that the temporary of a long name still fits.
fn sibling(target: &Path, suffix: &str) -> PathBuf {
    let name = target.file_name().map(|n| n.to_string_lossy()).unwrap_or_default();
    let mut cut = name.len().min(64);
    while !name.is_char_boundary(cut) {
        cut -= 1;
    }
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    target.with_file_name(format!(".{}.{}.{n}.{suffix}", &name[..cut], std::process::id()))
}

/// Run `make` on fresh siblings of `target` until one does not exist yet (a
/// leftover of a dead process that had our pid may hold a name).
fn fresh<T>(
    target: &Path,
    suffix: &str,
    mut make: impl FnMut(&Path) -> std::io::Result<T>,
) -> std::io::Result<(PathBuf, T)> {
    let mut tries = 0;
    loop {
        let p = sibling(target, suffix);
        match make(&p) {
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists && tries < 100 => tries += 1,
            r => return r.map(|t| (p, t)),
        }
    }
}

/// Whether a file name is a temporary or backup of this writer,
/// `.<name>.<pid>.<counter>.tmp` or `.bak` where `<name>` is a name the
/// generator writes (`*.rs`, `*.txt`; or its first 64 bytes, as
/// `sibling` cuts long names), or of the writer before it,
/// `<module>.tmp~` (`<module>` of ASCII lower-case letters, digits and
/// `_`). Anything else, `.a.b.1.2.tmp` or `My File.tmp~`, is someone else's.
pub fn is_leftover(name: &str) -> bool {
    if let Some(stem) = name.strip_suffix(".tmp~") {
        return !stem.is_empty()
            && stem
                .bytes()
                .all(|b| b.is_ascii_lowercase() || b.is_ascii_digit() || b == b'_');
    }
    let Some(stem) = name.strip_suffix(".tmp").or_else(|| name.strip_suffix(".bak")) else {
        return false;
    };
    let mut parts = stem.rsplitn(3, '.');
    let digits = |s: Option<&str>| s.is_some_and(|s| !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit()));
    let ours = |r: &str| {
        let target = &r[1..];
        !target.is_empty() && (target.ends_with(".rs") || target.ends_with(".txt") || target.len() == 64)
    };
    digits(parts.next()) && digits(parts.next()) && parts.next().is_some_and(|r| r.starts_with('.') && ours(r))
}

/// Whether `line` is a first line the generator writes: `// @generated by
/// modelc <version> from <inputs>. Do not edit.` or `... (model hash ...).
/// Do not edit.` (Rust files), or `# Equations of <model> (<file>),
/// generated by modelc <version>. Do not edit.` (listings), of any version
/// (`<version>`: ASCII letters, digits, `.`, `-`, `+`). A line that merely
/// mentions "generated by modelc" is not one.
pub fn is_header_line(line: &str) -> bool {
    let version = |v: &str| {
        !v.is_empty()
            && v.bytes()
                .all(|b| b.is_ascii_alphanumeric() || matches!(b, b'.' | b'-' | b'+'))
    };
    if let Some(rest) = line.strip_prefix("// @generated by modelc ") {
        return rest.split_once(' ').is_some_and(|(v, rest)| {
            version(v)
                && rest.len() > "from . Do not edit.".len()
                && rest.starts_with("from ")
                && rest.ends_with(". Do not edit.")
        });
    }
    if let Some(rest) = line.strip_prefix("# Equations of ") {
        return rest
            .strip_suffix(". Do not edit.")
            .and_then(|b| b.rsplit_once("), generated by modelc "))
            .is_some_and(|(m, v)| version(v) && m.contains(" ("));
    }
    false
}

/// Whether a file's first line is a header the generator writes
/// ([`is_header_line`]). Non-regular files are never read and never
/// generated.
pub fn is_generated(path: &Path) -> bool {
    if !std::fs::metadata(path).is_ok_and(|m| m.is_file()) {
        return false;
    }
    let mut head = Vec::new();
    // a header names the inputs: read enough for a long path
    let ok = std::fs::File::open(path).and_then(|f| f.take(8192).read_to_end(&mut head));
    let head = String::from_utf8_lossy(&head);
    ok.is_ok() && head.lines().next().is_some_and(is_header_line)
}

/// A relative path of plain names (no `..`, no root).
fn check_relative(p: &Path) -> Result<(), GenError> {
    let plain = p.components().count() > 0 && p.components().all(|c| matches!(c, Component::Normal(_)));
    if plain {
        Ok(())
    } else {
        Err(GenError::Io(format!(
            "error: internal: generated path `{}` is not a plain relative path",
            p.display()
        )))
    }
}

/// The content of a regular file at `p` (links followed), else `None`.
fn current(p: &Path) -> Option<Vec<u8>> {
    if std::fs::metadata(p).is_ok_and(|m| m.is_file()) {
        std::fs::read(p).ok()
    } else {
        None
    }
}

// ---------------------------------------------------------------- survey

/// The state of an output folder against what a run produces.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Survey {
    /// Produced files missing or different on disk.
    pub stale: Vec<PathBuf>,
    /// Generated files (by their first line) in the folders of produced
    /// files, with a produced extension, that no input produces any more.
    pub orphans: Vec<PathBuf>,
    /// Files there that are neither produced nor generated: left alone.
    pub foreign: Vec<PathBuf>,
    /// Temporaries and backups of interrupted runs.
    pub leftovers: Vec<PathBuf>,
}

impl Survey {
    /// Nothing stale, orphaned or left over.
    pub fn is_clean(&self) -> bool {
        self.stale.is_empty() && self.orphans.is_empty() && self.leftovers.is_empty()
    }
}

/// Compare the folder `root` with `files` (all paths relative to `root`).
/// Only the folders that hold produced files are scanned, and in each only
/// names with an extension produced there (`src/*.rs`, `equations/*.txt`).
pub fn survey(root: &Path, files: &[GeneratedFile]) -> Result<Survey, GenError> {
    let mut s = Survey::default();
    let mut dirs: Vec<(PathBuf, Vec<std::ffi::OsString>)> = Vec::new();
    for f in files {
        check_relative(&f.path)?;
        if current(&root.join(&f.path)).as_deref() != Some(f.contents.as_bytes()) {
            s.stale.push(f.path.clone());
        }
        let dir = f.path.parent().unwrap_or(Path::new("")).to_path_buf();
        let ext = f.path.extension().unwrap_or_default().to_os_string();
        match dirs.iter_mut().find(|d| d.0 == dir) {
            Some(d) if !d.1.contains(&ext) => d.1.push(ext),
            Some(_) => {}
            None => dirs.push((dir, vec![ext])),
        }
    }
    for (dir, exts) in &dirs {
        let rd = match std::fs::read_dir(root.join(dir)) {
            Ok(rd) => rd,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => continue,
            Err(e) => return Err(io(&root.join(dir), "cannot read the folder", e)),
        };
        let mut names: Vec<_> = rd.filter_map(|e| e.ok().map(|e| e.file_name())).collect();
        names.sort();
        for name in names {
            let rel = dir.join(&name);
            if is_leftover(&name.to_string_lossy()) {
                s.leftovers.push(rel);
            } else if exts.contains(&Path::new(&name).extension().unwrap_or_default().to_os_string())
                && !files.iter().any(|f| f.path == rel)
            {
                if is_generated(&root.join(&rel)) {
                    s.orphans.push(rel);
                } else {
                    s.foreign.push(rel);
                }
            }
        }
    }
    Ok(s)
}

// ---------------------------------------------------------------- commit

/// What [`commit`] did (paths relative to the output folder).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Written {
    /// Files created or replaced.
    pub changed: Vec<PathBuf>,
    /// Files removed as asked.
    pub removed: Vec<PathBuf>,
    /// Leftovers of interrupted runs deleted.
    pub leftovers: Vec<PathBuf>,
}

/// One step of the commit, and how to undo it.
enum Done {
    /// `target` is new: undo by removing it.
    Created(PathBuf),
    /// `target` replaced; the old file is at `backup` (a hard link), or,
    /// where hard links are not supported, only its bytes are known.
    Replaced {
        target: PathBuf,
        backup: Result<PathBuf, Vec<u8>>,
    },
    /// `target` removed by renaming it to `backup`.
    Removed { target: PathBuf, backup: PathBuf },
}

/// Update the locked folder: write every file of `files` whose content
/// differs, with `root_file` (the crate root, e.g. `src/lib.rs`) renamed into
/// place after all others, then remove `remove`; all or nothing (see the
/// module docs). Two files with one path, or a path that is not plain and
/// relative, are refused before anything is written. After a successful
/// update, leftovers of interrupted runs in the folders written are deleted.
pub fn commit(
    lock: &OutputLock,
    files: &[GeneratedFile],
    root_file: Option<&Path>,
    remove: &[PathBuf],
) -> Result<Written, GenError> {
    let root = lock.dir();
    for (i, f) in files.iter().enumerate() {
        check_relative(&f.path)?;
        if files[..i].iter().any(|g| g.path == f.path) {
            let why = if Some(f.path.as_path()) == root_file {
                "a generated module would overwrite the crate root; no model may be named after it"
            } else {
                "two generated files have this path"
            };
            return Err(GenError::Io(format!("error: {}: {why}", root.join(&f.path).display())));
        }
    }
    for r in remove {
        check_relative(r)?;
        if files.iter().any(|f| f.path == *r) || Some(r.as_path()) == root_file {
            return Err(GenError::Io(format!(
                "error: internal: {} is both written and removed",
                r.display()
            )));
        }
    }
    // the files that changed, the crate root last; a file there that the
    // generator did not write is never replaced
    let mut order: Vec<(&GeneratedFile, Option<Vec<u8>>)> = Vec::new();
    for f in files {
        let target = root.join(&f.path);
        let old = current(&target);
        if old.as_deref() != Some(f.contents.as_bytes()) {
            if old.is_some() && !is_generated(&target) {
                return Err(GenError::Io(format!(
                    "error: {}: exists and was not written by modelc (its first line is not a modelc header); \
                     generate would replace it: move it away, or generate into another folder\n  = note: nothing was changed in {}",
                    target.display(),
                    root.display()
                )));
            }
            order.push((f, old));
        }
    }
    order.sort_by_key(|(f, _)| Some(f.path.as_path()) == root_file);
    let mut created_dirs = Vec::new();
    let mut staged: Vec<PathBuf> = Vec::new();
    let mut done = Vec::new();
    let r = stage(root, &order, &mut created_dirs, &mut staged)
        .and_then(|()| apply(root, &order, &staged, remove, &mut done));
    if let Err(e) = r {
        let mut problems = undo(done);
        for t in &staged {
            let _ = std::fs::remove_file(t);
        }
        for d in created_dirs.iter().rev() {
            if std::fs::remove_dir(d).is_err() {
                problems.push(format!("{}: could not remove the new folder", d.display()));
            }
        }
        let GenError::Io(mut msg) = e else { return Err(e) };
        if problems.is_empty() {
            msg.push_str(&format!("\n  = note: nothing was changed in {}", root.display()));
        } else {
            msg.push_str("\n  = note: the folder could not be fully restored:");
            for p in problems {
                msg.push_str(&format!("\n    {p}"));
            }
        }
        return Err(GenError::Io(msg));
    }
    for d in &done {
        if let Done::Replaced { backup: Ok(b), .. } | Done::Removed { backup: b, .. } = d {
            let _ = std::fs::remove_file(b);
        }
    }
    let mut dirs: Vec<PathBuf> = files
        .iter()
        .map(|f| &f.path)
        .chain(remove)
        .filter_map(|p| p.parent().map(Path::to_path_buf))
        .collect();
    dirs.sort();
    dirs.dedup();
    sync_dirs(root, &dirs);
    let mut written = Written {
        changed: order.iter().map(|(f, _)| f.path.clone()).collect(),
        removed: remove.to_vec(),
        leftovers: Vec::new(),
    };
    // leftovers of interrupted runs: we hold the lock, nobody else writes here
    for d in &dirs {
        let Ok(rd) = std::fs::read_dir(root.join(d)) else {
            continue;
        };
        for e in rd.flatten() {
            if is_leftover(&e.file_name().to_string_lossy()) && std::fs::remove_file(e.path()).is_ok() {
                written.leftovers.push(d.join(e.file_name()));
            }
        }
    }
    written.leftovers.sort();
    Ok(written)
}

/// Write every changed file to a fresh temporary next to its target.
fn stage(
    root: &Path,
    order: &[(&GeneratedFile, Option<Vec<u8>>)],
    created_dirs: &mut Vec<PathBuf>,
    staged: &mut Vec<PathBuf>,
) -> Result<(), GenError> {
    for (f, _) in order {
        let target = root.join(&f.path);
        let mut dir = root.to_path_buf();
        for c in f.path.parent().into_iter().flat_map(Path::components) {
            dir.push(c);
            if std::fs::symlink_metadata(&dir).is_err() {
                std::fs::create_dir(&dir).map_err(|e| io(&dir, "cannot create the folder", e))?;
                created_dirs.push(dir.clone());
            }
        }
        let open = |p: &Path| std::fs::OpenOptions::new().write(true).create_new(true).open(p);
        let (tmp, mut out) = fresh(&target, "tmp", open).map_err(|e| io(&target, "cannot stage", e))?;
        staged.push(tmp.clone());
        out.write_all(f.contents.as_bytes())
            .and_then(|_| out.sync_all())
            .map_err(|e| io(&target, &format!("cannot stage (as {})", tmp.display()), e))?;
    }
    Ok(())
}

/// Rename the staged files into place (in `order`), then remove `remove`.
fn apply(
    root: &Path,
    order: &[(&GeneratedFile, Option<Vec<u8>>)],
    staged: &[PathBuf],
    remove: &[PathBuf],
    done: &mut Vec<Done>,
) -> Result<(), GenError> {
    for ((f, old), tmp) in order.iter().zip(staged) {
        let target = root.join(&f.path);
        let backup = match std::fs::symlink_metadata(&target) {
            Err(_) => None,
            Ok(m) if m.is_dir() => {
                return Err(GenError::Io(format!(
                    "error: {}: is a folder where a generated file should be",
                    target.display()
                )))
            }
            Ok(_) => Some(match fresh(&target, "bak", |b| std::fs::hard_link(&target, b)) {
                Ok((b, ())) => Ok(b),
                Err(e) => match old {
                    Some(bytes) => Err(bytes.clone()),
                    None => return Err(io(&target, "cannot back up the old file", e)),
                },
            }),
        };
        match std::fs::rename(tmp, &target) {
            Ok(()) => done.push(match backup {
                None => Done::Created(target),
                Some(backup) => Done::Replaced { target, backup },
            }),
            Err(e) => {
                if let Some(Ok(b)) = backup {
                    let _ = std::fs::remove_file(b);
                }
                return Err(io(&target, "cannot write", e));
            }
        }
    }
    for r in remove {
        let target = root.join(r);
        let (backup, ()) = fresh(&target, "bak", |b| {
            if std::fs::symlink_metadata(b).is_ok() {
                return Err(std::io::ErrorKind::AlreadyExists.into());
            }
            std::fs::rename(&target, b)
        })
        .map_err(|e| io(&target, "cannot remove", e))?;
        done.push(Done::Removed { target, backup });
    }
    Ok(())
}

/// Undo `done` in reverse order; returns what could not be undone.
fn undo(done: Vec<Done>) -> Vec<String> {
    let mut problems = Vec::new();
    for d in done.into_iter().rev() {
        let r = match &d {
            Done::Created(t) => std::fs::remove_file(t).map_err(|e| (t, e)),
            Done::Replaced { target, backup: Ok(b) } | Done::Removed { target, backup: b } => {
                std::fs::rename(b, target).map_err(|e| (target, e))
            }
            Done::Replaced {
                target,
                backup: Err(bytes),
            } => {
                let tmp = sibling(target, "tmp");
                std::fs::write(&tmp, bytes)
                    .and_then(|_| std::fs::rename(&tmp, target))
                    .map_err(|e| {
                        let _ = std::fs::remove_file(&tmp);
                        (target, e)
                    })
            }
        };
        if let Err((t, e)) = r {
            let kept = match &d {
                Done::Replaced { backup: Ok(b), .. } | Done::Removed { backup: b, .. } => {
                    format!(" (the old file is kept as {})", b.display())
                }
                _ => String::new(),
            };
            problems.push(format!("{}: {e}{kept}", t.display()));
        }
    }
    problems
}

/// Make the renames durable (best effort: not every platform syncs folders).
fn sync_dirs(root: &Path, dirs: &[PathBuf]) {
    for d in dirs {
        if let Ok(f) = std::fs::File::open(root.join(d)) {
            let _ = f.sync_all();
        }
    }
}

/// Lock `root` and write the files of `files` whose content changed, all or
/// nothing (the build.rs API's writer: no crate root, nothing removed).
/// Returns the paths written.
pub fn write_if_changed(root: &Path, files: &[GeneratedFile]) -> Result<Vec<PathBuf>, GenError> {
    let lock = OutputLock::acquire(root)?;
    let w = commit(&lock, files, None, &[])?;
    Ok(w.changed.iter().map(|p| root.join(p)).collect())
}
