//! Farm simulator (filled by the sim issue).
