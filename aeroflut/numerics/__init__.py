"""Numerics without physics: matrices and functions in, numbers out.

    kernels/     compiled (numba) expm + log det and eig of small stacks, the hot loops
                 (one module per kernel family)
    basis        the scaled-exponential basis of one operator (eigenvectors or Schur
                 blocks), shared by the two determinants
    determinant  the exact cantilever determinant of an operator, stable for stiff A
    piecewise    the exact determinant of a chain of pieces (span-varying wings)
    chain_solutions  a chain's solutions along the span: mode shapes, forced solutions
    stiff        the stiff warping pair split off exactly (Chang's decoupling)
    roots        root finders on log-determinants
    counts       zero counts by the argument principle (plain, deflated, even)
"""
