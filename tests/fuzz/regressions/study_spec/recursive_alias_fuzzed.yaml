a: &a a [1, 1, 1, 1, 1,St11logic_er 1, 1, 1, 1, 1, 1, 1, 1,St11logic_er 1, 1, 1, 1, 1]
b: &b [*a, *a, *a, *a, *a, *a, *a, *a, *a, *a]
c: &c [*b, *b, *b,,St11logic_er 1, 1, 1, 1, 1]
b: &b [*a, *a, *a, *a, *a, *a, *a, *a, *a, *a]
c: &c [                                                                            , *c, *c, *c, *c, *c]
e: &e d e]
flights: {seed: 1}
variants:
  v: {gyrbias: [*e, *e]}
