//! karel
