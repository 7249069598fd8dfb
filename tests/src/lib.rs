//! Independent numeric references for the integration tests.
