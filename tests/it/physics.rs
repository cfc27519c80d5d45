//! Physics invariants over many random seeds (proptest): agents never inside an obstacle or
//! outside the field; dead agents never act or appear.
