/* The servo over a recorded test vector: the board's binary computes what the sim ran.
 *
 * A vector (lls_board/servo_vectors.py, which documents the format) holds every
 * call the MuJoCo loop made to the firmware's servo over one run, in order:
 * lls_servo_init (config, sample, step-0 plans), then per control period
 * lls_servo_sense (the sample), the plan loads (plan, time) and
 * lls_servo_command, and the CRC-32 of everything the servo answered (events,
 * verdicts, setpoints, the final counters) in the sim, where the servo is the
 * host library liblls_firmware.so. This program makes the same calls on the
 * same servo sources and prints the CRC of its answers; it is built twice by
 * scripts/build_firmware.sh:
 *   host (glibc, x86-64):   build_firmware/host_tests/test_servo_vectors FILE
 *   board (newlib, Cortex-M7 FPv5-D16 hard float, QEMU mps2-an500, semihosting):
 *     scripts/run_qemu_test.sh build_firmware/mps2_an500/qemu_tests/test_servo_vectors.elf -append FILE
 *     (the file name reaches the board as the semihosting command line, SYS_GET_CMDLINE:
 *     "<elf> <file>", split at its last space, so the path must have none; the file is
 *     read with semihosting file I/O: newlib rdimon's fopen / fread)
 * Both must print the recorded CRC. The vector file is the plain form
 * (servo_vectors.expand writes it from a stored .svec.xz).
 *
 * Bit for bit, with no tolerance. The servo's libm calls are ceil, fabs and
 * isfinite, exact in every IEEE library (their results need no rounding; at
 * -O2 on the M7 they are single instructions, ceil a VRINTP), and pow(s, 2.0),
 * pow(s, 3.0), in the crank's hermite reset profile (LLS_RESET_HERMITE) only.
 * The recorded vectors run the ramp-hold profile (the header's flag bit 0 says
 * hermite; the program prints which), so pow never runs there. Where it does,
 * the builds differ, not (as far as seen) glibc and newlib: at -O1 and above GCC
 * folds pow(s, 2.0) to s * s, while the sim's liblls_firmware.so (colcon, no -O)
 * calls glibc's pow(s, 2.0), which is not always s * s: over a 20 s hermite run
 * at 1.0 m/s (not stored) this program on the host and under QEMU agreed with each
 * other and differed from the sim in the crank's position and velocity setpoints
 * of 6 periods in 20000, by <= 5e-14 relative (newlib's and glibc's pow(s, 3.0)
 * agreed on every sample). A hermite vector would need those two fields compared
 * within 1e-12 relative instead of by CRC, i.e. stored.
 *
 * The periods are also bracketed with lls_insn_mark_* calls (empty, not inlined)
 * for the instruction-count plugin (insn_count_plugin.c, benchmarks/bench_firmware.py):
 *   lls_insn_mark_begin(); <the call>; lls_insn_mark_sense() / _load() / _command()
 * and one lls_insn_mark_begin(); lls_insn_mark_calibrate() pair first (the
 * markers' own cost). They cost a few instructions a call and change no result.
 *
 * Exit status: 0 when the CRC, the output length and every checkpoint match the
 * recording; 1 when they do not; 2 when the file cannot be read or is malformed.
 */
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "lls_fw/crc32.h"
#include "lls_fw/servo.h"

/* The vector's structs are these structs' bytes: the same layout on x86-64 and ARM AAPCS. */
_Static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "vectors are little-endian");
_Static_assert(sizeof(lls_servo_config) == 80, "lls_servo_config layout");
_Static_assert(sizeof(lls_servo_input) == 56 && offsetof(lls_servo_input, contact) == 40
                   && offsetof(lls_servo_input, yaw_rate) == 48, "lls_servo_input layout");
_Static_assert(sizeof(lls_stance_plan) == 104 && offsetof(lls_stance_plan, course) == 96, "lls_stance_plan layout");
_Static_assert(sizeof(lls_swing_plan) == 56 && offsetof(lls_swing_plan, recirculation_fraction) == 48,
               "lls_swing_plan layout");
_Static_assert(sizeof(lls_joint_setpoint) == 40, "lls_joint_setpoint layout");
_Static_assert(sizeof(lls_servo_counters) == 60, "lls_servo_counters layout");

#define HEADER_SIZE 80u
#define FLAG_HERMITE 1u

/* ------------------------------------------------------------------ instruction-count markers */
#define LLS_MARK __attribute__((noinline, noipa, used))
LLS_MARK void lls_insn_mark_begin(void) { __asm volatile("" ::: "memory"); }
LLS_MARK void lls_insn_mark_calibrate(void) { __asm volatile("" ::: "memory"); }
LLS_MARK void lls_insn_mark_sense(void) { __asm volatile("" ::: "memory"); }
LLS_MARK void lls_insn_mark_load(void) { __asm volatile("" ::: "memory"); }
LLS_MARK void lls_insn_mark_command(void) { __asm volatile("" ::: "memory"); }

/* ------------------------------------------------------------------ the output stream */
static uint32_t out_crc;
static uint32_t out_bytes;

static void out(const void *data, size_t length)
{
    out_crc = lls_crc32_update(out_crc, (const uint8_t *)data, length);
    out_bytes += (uint32_t)length;
}

static void out_u8(uint8_t value)
{
    out(&value, 1u);
}

/* n, then each event packed: kind, side, has_yaw, time, hip_angle, crank_angle, yaw, step_index (43 bytes). */
static void out_events(const lls_leg_event *events, uint32_t n)
{
    out_u8((uint8_t)n);
    for (uint32_t i = 0u; i < n; ++i) {
        const lls_leg_event *e = &events[i];
        uint8_t b[43];
        b[0] = e->kind;
        b[1] = e->side;
        b[2] = e->has_yaw;
        memcpy(&b[3], &e->time, 8u);
        memcpy(&b[11], &e->hip_angle, 8u);
        memcpy(&b[19], &e->crank_angle, 8u);
        memcpy(&b[27], &e->yaw, 8u);
        memcpy(&b[35], &e->step_index, 8u);
        out(b, sizeof b);
    }
}

/* ------------------------------------------------------------------ reading */
static FILE *vector_file;

static int take(void *dst, size_t length)
{
    return fread(dst, 1u, length, vector_file) == length;
}

static uint32_t le32(const uint8_t *b)
{
    return (uint32_t)b[0] | ((uint32_t)b[1] << 8) | ((uint32_t)b[2] << 16) | ((uint32_t)b[3] << 24);
}

static lls_servo servo;   /* static: 1.2 KB, not on the stack */

static int replay(const char *path)
{
    uint8_t header[HEADER_SIZE];
    lls_servo_config config;
    lls_servo_input input;
    lls_stance_plan stance[LLS_NUM_SIDES];
    lls_swing_plan swing[LLS_NUM_SIDES];
    lls_leg_event events[LLS_NUM_SIDES];
    lls_joint_setpoint setpoints[LLS_NUM_JOINTS];
    char name[41];
    uint32_t periods, loads, every, crc_recorded, bytes_recorded, flags;
    uint32_t n_periods = 0u, n_loads = 0u, n_events = 0u, n_checkpoints = 0u;
    int64_t first_bad_checkpoint = -1;
    double period_time = 0.0;
    int open_period = 0;

    vector_file = fopen(path, "rb");
    if (vector_file == NULL) {
        printf("servo_vectors: cannot open %s\n", path);
        return 2;
    }
    setvbuf(vector_file, NULL, _IOFBF, 16384);
    if (!take(header, sizeof header) || memcmp(header, "LLSSVEC1", 8u) != 0 || le32(&header[8]) != 1u) {
        printf("servo_vectors: %s is not a servo vector (version 1)\n", path);
        return 2;
    }
    periods = le32(&header[12]);
    loads = le32(&header[16]);
    every = le32(&header[20]);
    crc_recorded = le32(&header[24]);
    bytes_recorded = le32(&header[28]);
    flags = le32(&header[32]);
    memcpy(name, &header[40], 40u);
    name[40] = '\0';
    if (!take(&config, sizeof config) || !take(&input, sizeof input) || !take(stance, sizeof stance)
        || !take(swing, sizeof swing)) {
        printf("servo_vectors: %s: short init\n", path);
        return 2;
    }

    out_crc = 0u;
    out_bytes = 0u;
    lls_insn_mark_begin();
    lls_insn_mark_calibrate();
    out_u8((uint8_t)lls_servo_init(&servo, &config, &input, stance, swing));

    for (;;) {
        uint8_t tag;
        if (!take(&tag, 1u)) {
            printf("servo_vectors: %s: no end record\n", path);
            return 2;
        }
        if (tag == 'P') {
            uint32_t n;
            if (open_period || !take(&input, sizeof input)) {
                break;
            }
            lls_insn_mark_begin();
            n = lls_servo_sense(&servo, &input, events);
            lls_insn_mark_sense();
            out_events(events, n);
            n_events += n;
            period_time = input.time;
            open_period = 1;
        } else if (tag == 'S' || tag == 'W') {
            double time;
            uint8_t verdict;
            if (!open_period || !take(&time, sizeof time)) {
                break;
            }
            if (tag == 'S') {
                lls_stance_plan plan;
                if (!take(&plan, sizeof plan)) {
                    break;
                }
                lls_insn_mark_begin();
                verdict = (uint8_t)lls_servo_load_stance(&servo, &plan, time);
                lls_insn_mark_load();
            } else {
                lls_swing_plan plan;
                if (!take(&plan, sizeof plan)) {
                    break;
                }
                lls_insn_mark_begin();
                verdict = (uint8_t)lls_servo_load_swing(&servo, &plan, time);
                lls_insn_mark_load();
            }
            out_u8(verdict);
            n_loads += 1u;
        } else if (tag == 'C') {
            if (!open_period) {
                break;
            }
            lls_insn_mark_begin();
            lls_servo_command(&servo, period_time, setpoints);
            lls_insn_mark_command();
            out(setpoints, sizeof setpoints);
            open_period = 0;
            n_periods += 1u;
        } else if (tag == 'K') {
            uint8_t b[4];
            if (!take(b, sizeof b)) {
                break;
            }
            if (le32(b) != out_crc && first_bad_checkpoint < 0) {
                first_bad_checkpoint = (int64_t)n_periods;
                printf("servo_vectors %s: first difference in periods %lu to %lu (checkpoint CRC 0x%08lx, "
                       "recorded 0x%08lx)\n",
                       name, (unsigned long)(n_periods > every ? n_periods - every : 0u),
                       (unsigned long)n_periods - 1u, (unsigned long)out_crc, (unsigned long)le32(b));
            }
            n_checkpoints += 1u;
        } else if (tag == 'E') {
            const lls_servo_counters *c = lls_servo_get_counters(&servo);
            int ok;
            out(c, sizeof *c);
            fclose(vector_file);
            ok = out_crc == crc_recorded && out_bytes == bytes_recorded && first_bad_checkpoint < 0
                 && n_periods == periods && n_loads == loads && !open_period;
            printf("servo_vectors %s: %lu periods, %lu loads, %lu events, %lu checkpoints, reset profile %s, "
                   "plans loaded %lu repeated %lu late %lu/%lu; lls_servo %lu B\n",
                   name, (unsigned long)n_periods, (unsigned long)n_loads, (unsigned long)n_events,
                   (unsigned long)n_checkpoints, (flags & FLAG_HERMITE) ? "hermite (pow)" : "ramp-hold (no pow)",
                   (unsigned long)c->plans_loaded, (unsigned long)c->plans_repeated,
                   (unsigned long)c->stance_plans_late, (unsigned long)c->swing_plans_late,
                   (unsigned long)sizeof servo);
            printf("servo_vectors %s: output %lu B crc 0x%08lx recorded %lu B crc 0x%08lx %s\n", name,
                   (unsigned long)out_bytes, (unsigned long)out_crc, (unsigned long)bytes_recorded,
                   (unsigned long)crc_recorded, ok ? "OK" : "MISMATCH");
            return ok ? 0 : 1;
        } else {
            break;
        }
    }
    printf("servo_vectors: %s: malformed record after period %lu\n", path, (unsigned long)n_periods);
    return 2;
}

#if defined(__arm__)
/* The semihosting command line (SYS_GET_CMDLINE, 0x15): "<elf> <vector file>" from QEMU's -append. */
static int semihosting_cmdline(char *buffer, size_t size)
{
    struct {
        char *buffer;
        uint32_t size;
    } block = {buffer, (uint32_t)size - 1u};
    register uint32_t r0 __asm("r0") = 0x15u;
    register void *r1 __asm("r1") = &block;
    __asm volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
    if (r0 != 0u) {
        return 0;
    }
    buffer[block.size] = '\0';
    return 1;
}

int main(void)
{
    static char cmdline[512];
    const char *path;
    if (!semihosting_cmdline(cmdline, sizeof cmdline)) {
        printf("servo_vectors: no semihosting command line (run with -append FILE)\n");
        return 2;
    }
    path = strrchr(cmdline, ' ');
    if (path == NULL) {
        printf("servo_vectors: usage: qemu ... -kernel test_servo_vectors.elf -append FILE (got '%s')\n", cmdline);
        return 2;
    }
    return replay(path + 1);
}
#else
int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: %s VECTOR_FILE (the plain form: lls_board.servo_vectors.expand)\n", argv[0]);
        return 2;
    }
    return replay(argv[1]);
}
#endif
