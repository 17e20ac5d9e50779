# An alias inside its own anchor: a node that contains itself, which a walk over the
# spec followed until the stack overflowed (found by fuzz_study_spec).
flights: &c [1, *c]
