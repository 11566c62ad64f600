//! wbc-core: the hybrid kinematic/dynamic whole-body controller of
//! Galdeano, Chemori, Krut and Fraisse (IJHR 2021).
