/* bn_repr: doubles written as Python's repr writes them, for the traces of a bnc step
 * driver to be byte-identical to the Python backend's.  Fixed code shipped with bnc and
 * copied beside the generated files; C99, no heap. */
#ifndef BN_REPR_H
#define BN_REPR_H

#define BN_REPR_MAX 32

/* Writes x into `out` (at least BN_REPR_MAX bytes) as a JSON value: the shortest digits
 * that read back to x, and among those the nearest to x, in positional notation for
 * decimal exponents -4 .. 15 and scientific notation (1e-05, 1.5e+16) otherwise; nan and
 * the infinities as the strings "NaN", "Infinity", "-Infinity".  Returns the length. */
int bn_repr(double x, char *out);

#endif
