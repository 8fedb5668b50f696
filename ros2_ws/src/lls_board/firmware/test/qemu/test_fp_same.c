/* The same doubles on the host and on the board.
 *
 * Sums 0.5 (1 - q) - 0.02 qd + sin(q) over 1000 points, q_i = 0.001 i
 * (i = 0..999), qd = 0.1, and prints the sum with 17 significant digits: the
 * host build (glibc, x86-64) and the board build (newlib, Cortex-M7 FPv5-D16
 * under QEMU) must print the same string, 707.52692033131461 (firmware-
 * toolchain.md), with -O2 -ffp-contract=off on both (without it GCC may fuse
 * the multiply-adds on one target and not the other).
 *
 * sin() is libm's on each side (glibc's, newlib's). Over these 1000 arguments in
 * [0, 1) the two libraries agree to the last bit, which this test shows; a
 * future test of other functions or ranges (atan2, cos of large arguments) must
 * not assume it, and compare within a stated tolerance where they differ.
 *
 * Exit status 0 when the sum is the expected string, 1 otherwise.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#define EXPECTED "707.52692033131461"

int main(void)
{
    volatile double qd = 0.1;   /* volatile: no constant folding of the sum */
    double sum = 0.0;
    for (int i = 0; i < 1000; ++i) {
        double q = 0.001 * (double)i;
        sum += 0.5 * (1.0 - q) - 0.02 * qd + sin(q);
    }
    char text[40];
    snprintf(text, sizeof text, "%.17g", sum);
    printf("fp_same sum %s\n", text);
    if (strcmp(text, EXPECTED) != 0) {
        printf("fp_same FAIL: expected %s\n", EXPECTED);
        return 1;
    }
    printf("fp_same OK\n");
    return 0;
}
