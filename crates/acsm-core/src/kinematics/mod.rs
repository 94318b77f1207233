//! kin
