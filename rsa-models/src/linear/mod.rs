//! Linear models on fixed features, solved exactly with faer.
