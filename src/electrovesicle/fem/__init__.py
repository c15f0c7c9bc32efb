"""The discretization: mesh, quadrature, weak forms, the discretized problem, potentials, Maxwell stress."""
