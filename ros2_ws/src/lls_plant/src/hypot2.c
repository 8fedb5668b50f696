/* The hypot of CPython's math.hypot, for two finite or infinite numbers (hypot2.h). */
#include "lls_plant/hypot2.h"

#include <float.h>
#include <math.h>

typedef struct {
    double hi, lo;
} double_length;

/* a + b = hi + lo exactly (|a| >= |b|). */
static double_length fast_two_sum(double a, double b)
{
    const double_length r = {a + b, (a - (a + b)) + b};
    return r;
}

/* x y = hi + lo exactly. */
static double_length two_product(double x, double y)
{
    const double_length r = {x * y, fma(x, y, -(x * y))};
    return r;
}

double lls_hypot2(double x, double y)
{
    const double ax = fabs(x), ay = fabs(y);
    double max = 0.0, unscale = 1.0, scale, csum = 1.0, frac1 = 0.0, frac2 = 0.0, h, rest;
    double v[2];
    int max_e;
    double_length p, s;
    if (ax > max) {
        max = ax;
    }
    if (ay > max) {
        max = ay;
    }
    if (isinf(max)) {
        return max;
    }
    if (isnan(ax) || isnan(ay)) {
        return NAN;
    }
    if (max == 0.0) {
        return max;
    }
    v[0] = ax;
    v[1] = ay;
    frexp(max, &max_e);
    if (max_e < -1023) {          /* subnormal: lift to normal numbers first */
        v[0] /= DBL_MIN;
        v[1] /= DBL_MIN;
        max /= DBL_MIN;
        unscale = DBL_MIN;
        frexp(max, &max_e);
    }
    scale = ldexp(1.0, -max_e);
    for (int i = 0; i < 2; ++i) {
        const double scaled = v[i] * scale;
        p = two_product(scaled, scaled);
        s = fast_two_sum(csum, p.hi);
        csum = s.hi;
        frac1 += p.lo;
        frac2 += s.lo;
    }
    h = sqrt(csum - 1.0 + (frac1 + frac2));
    p = two_product(-h, h);
    s = fast_two_sum(csum, p.hi);
    csum = s.hi;
    frac1 += p.lo;
    frac2 += s.lo;
    rest = csum - 1.0 + (frac1 + frac2);
    h += rest / (2.0 * h);
    return unscale * (h / scale);
}
