/* bn_repr: see bn_repr.h.
 *
 * The shortest digits come from at most three correctly rounded conversions (snprintf's
 * %.*e), each checked by reading it back with strtod; no search over lengths.  Why three
 * suffice, for a normal double x:
 * - with 15 digits the decimals are further apart than x's rounding interval is wide, so at
 *   most one reads back to x, and it is the nearest 15-digit decimal; any shorter decimal
 *   that reads back is that one padded with zeros;
 * - with 17 digits the nearest decimal always reads back;
 * - with 16, when the nearest does not read back none does, except next to a power of two,
 *   whose interval is half as wide towards zero: there the 16 digits one unit further from
 *   zero may read back, and they are the only candidate.
 * A subnormal's interval is the same width for all of them, 2^-1074, so the digit count at
 * which decimals are spaced just wider than that plays the part of 15, one more that of 17. */
#include "bn_repr.h"

#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* The significant digits of x (finite, not 0) correctly rounded to `precision` digits:
 * into digits[] (returns how many) with the decimal exponent; whether they read back to x. */
static int bn_rounded(double x, int precision, char *digits, int *exponent, int *round_trips)
{
    char text[40];
    const char *p;
    int n = 0;
    snprintf(text, sizeof text, "%.*e", precision - 1, x);
    *round_trips = strtod(text, 0) == x;
    for (p = text + (text[0] == '-'); *p != 'e'; ++p) {
        if (*p != '.') {
            digits[n++] = *p;
        }
    }
    *exponent = atoi(p + 1);
    return n;
}

/* Adds one to the last of n digits, carrying; a carry out of the leading digit keeps n
 * digits by moving the exponent. */
static void bn_increment(char *digits, int n, int *exponent)
{
    int i = n - 1;
    while (i >= 0 && digits[i] == '9') {
        digits[i] = '0';
        --i;
    }
    if (i >= 0) {
        digits[i] = (char)(digits[i] + 1);
        return;
    }
    digits[0] = '1';
    *exponent += 1;
}

/* Whether the n digits d.ddd times 10^exponent, with x's sign, read back to x. */
static int bn_reads_back(double x, const char *digits, int n, int exponent)
{
    char text[48];
    int i, k = 0;
    if (x < 0.0) {
        text[k++] = '-';
    }
    text[k++] = digits[0];
    text[k++] = '.';
    for (i = 1; i < n; ++i) {
        text[k++] = digits[i];
    }
    text[k++] = '0';
    snprintf(text + k, sizeof text - (size_t)k, "e%d", exponent);
    return strtod(text, 0) == x;
}

/* A subnormal's shortest digits (see the top of the file). */
static int bn_shortest_subnormal(double x, char *digits, int *exponent)
{
    char power[16];
    int n, ok, e10, unique;
    n = bn_rounded(x, 17, digits, exponent, &ok);
    e10 = *exponent;
    snprintf(power, sizeof power, "1e%d", e10);
    if (fabs(x) < strtod(power, 0)) {   /* the 17 digits carried into the next power of ten */
        e10 -= 1;
    }
    unique = e10 + 324;   /* digits spaced 10^-323 apart: wider than 2^-1074 */
    if (unique >= 1) {
        n = bn_rounded(x, unique, digits, exponent, &ok);
        if (ok) {
            return n;
        }
    }
    return bn_rounded(x, unique >= 1 ? unique + 1 : 1, digits, exponent, &ok);
}

/* The shortest digits that read back to x (finite, not 0), the nearest of them to x. */
static int bn_shortest(double x, char *digits, int *exponent)
{
    char shorter[24];
    int n, e, sixteen_read_back, shorter_read_back, shorter_exponent, power_of_two;
    if (fabs(x) < DBL_MIN) {
        return bn_shortest_subnormal(x, digits, exponent);
    }
    power_of_two = frexp(x, &e) == 0.5 || frexp(x, &e) == -0.5;
    bn_rounded(x, 16, digits, exponent, &sixteen_read_back);
    if (sixteen_read_back || power_of_two) {
        n = bn_rounded(x, 15, shorter, &shorter_exponent, &shorter_read_back);
        if (shorter_read_back) {
            memcpy(digits, shorter, (size_t)n);
            *exponent = shorter_exponent;
            return n;
        }
    }
    if (sixteen_read_back) {
        return 16;
    }
    if (power_of_two) {
        e = *exponent;
        bn_increment(digits, 16, &e);
        if (bn_reads_back(x, digits, 16, e)) {
            *exponent = e;
            return 16;
        }
    }
    return bn_rounded(x, 17, digits, exponent, &shorter_read_back);
}

int bn_repr(double x, char *out)
{
    char digits[24];
    int n, exponent = 0, i, k = 0;
    if (x != x || x == HUGE_VAL || x == -HUGE_VAL) {
        const char *word = x != x ? "\"NaN\"" : (x > 0 ? "\"Infinity\"" : "\"-Infinity\"");
        strcpy(out, word);
        return (int)strlen(word);
    }
    if (x == 0.0) {
        strcpy(out, signbit(x) ? "-0.0" : "0.0");
        return signbit(x) ? 4 : 3;
    }
    n = bn_shortest(x, digits, &exponent);
    while (n > 1 && digits[n - 1] == '0') {
        --n;
    }
    if (x < 0.0) {
        out[k++] = '-';
    }
    if (exponent >= -4 && exponent < 16) {
        if (exponent < 0) {
            out[k++] = '0';
            out[k++] = '.';
            for (i = 0; i < -exponent - 1; ++i) {
                out[k++] = '0';
            }
            for (i = 0; i < n; ++i) {
                out[k++] = digits[i];
            }
        } else {
            for (i = 0; i <= exponent; ++i) {
                out[k++] = i < n ? digits[i] : '0';
            }
            out[k++] = '.';
            if (n > exponent + 1) {
                for (i = exponent + 1; i < n; ++i) {
                    out[k++] = digits[i];
                }
            } else {
                out[k++] = '0';
            }
        }
    } else {
        out[k++] = digits[0];
        if (n > 1) {
            out[k++] = '.';
            for (i = 1; i < n; ++i) {
                out[k++] = digits[i];
            }
        }
        k += sprintf(out + k, "e%c%02d", exponent < 0 ? '-' : '+', exponent < 0 ? -exponent : exponent);
    }
    out[k] = '\0';
    return k;
}
