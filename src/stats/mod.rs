//! Statistics of curve families: the expansion of a few measured curves into many (SPEC §2) and the quality report (SPEC §6).
