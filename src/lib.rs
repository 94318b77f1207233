//! acsm
