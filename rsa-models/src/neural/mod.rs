//! Neural models on burn (flex CPU backend).
