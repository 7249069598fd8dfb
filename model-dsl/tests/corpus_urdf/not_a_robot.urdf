<?xml version="1.0"?>
<sdf version="1.7">
  <model name="arm"/>
</sdf>
