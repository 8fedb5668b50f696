/* sqrt(x^2 + y^2) as CPython's math.hypot computes it (nearly always correctly
 * rounded: scaled squares as exact double-length products, a compensated sum, one
 * differential correction). libm's hypot may differ in the last bit, and the plant
 * must give the Python model's numbers to the bit (its casters' speed, the claws'
 * force). */
#ifndef LLS_PLANT_HYPOT2_H
#define LLS_PLANT_HYPOT2_H

double lls_hypot2(double x, double y);

#endif
