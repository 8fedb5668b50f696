/* Fuzz driver of the board firmware's input paths, for the host build under
 * AddressSanitizer and UBSan (gcc: -fsanitize=address,undefined,float-cast-overflow
 * -fno-sanitize-recover=all; CMakeLists.txt here, benchmarks/fuzz_firmware.py).
 *
 * Targets (each case is one byte string, so any case can be saved and replayed):
 *   decoder  the frame decoder (framing.c on cobs.c, crc32.c, protocol.c): byte
 *            streams of valid frames of every message type (built with the C
 *            encoder), then mutated: bit flips, byte insertions / deletions /
 *            overwrites, truncation, splices of two frames, runs of zeros, runs
 *            longer than a frame without a delimiter, frames with a correct CRC
 *            over a bad body (version, type, length), random bytes. Every byte
 *            is pushed (lls_frame_decoder_push) and the same stream is fed in
 *            random pieces (lls_frame_decoder_feed); both are checked against a
 *            reference decoder written here from docs/serial_protocol.md (own
 *            COBS, own bitwise CRC-32, own table of payload sizes): the status
 *            and cause of every chunk, the body of every valid frame, the
 *            counters; a valid frame's packet must pack back to its body; the
 *            decoder must resynchronise after a reset. Each chunk also goes
 *            through lls_cobs_decode and lls_parse_body on exact-size heap
 *            copies, so an over-read of one byte is an ASan report.
 *   plans    the plan validator (plan.c): structured random plans, each field
 *            drawn from in-range values, the bounds exactly and one ulp either
 *            side (nextafter), NaN (quiet, signalling, negative, payloads),
 *            +-inf, -0.0, huge, denormal, random bits; step indices around 0,
 *            2^31, 2^32 and the int64 ends; bad side bytes; the servo's stance
 *            counter around the plan's step. The verdict must be the one of the
 *            acceptance rules written out below (from docs/serial_protocol.md's
 *            STANCE_PLAN / SWING_PLAN table and plan.h's order of checks), the
 *            plan must survive the wire (pack, frame, decode) bit for bit (step
 *            index mod 2^32) and get the rules' verdict there too.
 *   encoder  lls_frame_encode_body / lls_frame_encode and lls_cobs_encode /
 *            lls_cobs_decode against exact-size output buffers (one byte short
 *            must be refused without a write past it), inputs up to 1 KiB (the
 *            254-byte COBS blocks), against a reference COBS encoder.
 *   board    (built when the firmware has lls_fw/board.h) sessions of the board's
 *            state machine (board.c, servo.c): host frames in pieces through
 *            lls_board_receive_bytes (CONFIG, plans, ARM, HEARTBEAT, bench streams,
 *            damaged and board -> host frames), control periods of a gait, TX
 *            drains, watchdog gaps, reboots; checked against a shadow frame
 *            decoder, the host's decoding of every byte the board sends, the
 *            rules' verdict on every PLAN_ACK and every plan the board holds
 *            ("no plan accepted that the model refused"), the currents commanded
 *            (zero disarmed, within the CONFIG's limit armed, never NaN). See
 *            run_board for the case bytes.
 *
 * Known deviations (firmware bugs reported, each matched narrowly, see `known`) are
 * counted and reported once each; they are failures with --strict. Anything else
 * found is a failure.
 *
 * Usage:
 *   fuzz_firmware [--seed N] [--decoder N] [--plans N] [--encoder N] [--board N]
 *                 [--corpus DIR]... [FILE...] [--write-corpus DIR]
 *                 [--emit-plans FILE|-] [--artifacts DIR] [--strict]
 * Without a case count or a corpus it runs 10^4 cases of each target. It prints
 * one line per target with its counts and time, then "failures N", and exits 1
 * on any failure (a sanitizer report aborts the run: the case's bytes are
 * printed and, with --artifacts, saved as crash-<target>.bin; replay a saved
 * case by passing its file). --emit-plans writes each plan case as a 108-byte
 * record (kind u8, side u8, step i64, current step i64, 11 f64 fields (a swing
 * plan's 5 then zeros), the C verdict u8, the rules' verdict u8; little-endian)
 * for the differential test against lls_control.leg_plans.plan_problem
 * (test_fuzz_firmware.py); with "-" the records go to stdout and the summary to
 * stderr. --write-corpus DIR writes the corpus (hand-made edge cases, then
 * generated cases of every kind and verdict; corpus/ here is the output of
 * --write-corpus corpus --seed 7).
 *
 * Case bytes: [0] target (0 decoder, 1 plans, 2 encoder, 3 board), then
 *   decoder  [1] the decoder's version, [2] flags (bit 0: no packet for push,
 *            bit 1: none for feed, bits 2-7: the piece sizes' seed), [3..] stream;
 *   plans    [1] kind (bit 0: 0 stance, 1 swing), [2] side, [3..10] step_index
 *            i64, [11..18] current step i64, [19..] the f64 fields in plan.h's
 *            order (missing bytes read as 0);
 *   encoder  [1] capacity byte, [2] mode (0 body, 1 message, 2 cobs encode,
 *            3 cobs decode; bits 2-7: a seq / a capacity slack), [3..] data;
 *   board    [1] flags, then operations (run_board).
 * A libFuzzer build (clang -fsanitize=fuzzer,address,undefined
 * -DLLS_FUZZ_LIBFUZZER) uses the same entry point, LLVMFuzzerTestOneInput.
 */
#define _POSIX_C_SOURCE 200809L

#include <dirent.h>
#include <errno.h>
#include <float.h>
#include <inttypes.h>
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#include "lls_fw/cobs.h"
#include "lls_fw/crc32.h"
#include "lls_fw/framing.h"
#include "lls_fw/plan.h"
#include "lls_fw/protocol.h"
#if defined(LLS_FUZZ_BOARD)
#include "lls_fw/board.h"
#endif

#include <signal.h>

#if defined(__SANITIZE_ADDRESS__)
#include <sanitizer/common_interface_defs.h>
#define LLS_FUZZ_HAVE_DEATH_CALLBACK 1
#endif

/* UBSan (gcc's runtime is not ASan's: no death callback) aborts at its first report,
 * so the SIGABRT handler below can name the case. UBSAN_OPTIONS still overrides. */
const char *__ubsan_default_options(void);
const char *__ubsan_default_options(void)
{
    return "abort_on_error=1:halt_on_error=1:print_stacktrace=1";
}

/* Used only by the generators of the driver's main (not in a libFuzzer build). */
#define MAYBE_UNUSED __attribute__((unused))

/* ======================================================================= the documented facts */
/* docs/serial_protocol.md: section 2 (framing) and 3 (types and payload sizes). */
#define DOC_VERSION 4u
#define DOC_MAX_ENCODED 160u            /* longest encoded frame accepted between delimiters */
#define DOC_HEADER 4u
#define DOC_CRC 4u
#define DOC_MAX_BODY (DOC_MAX_ENCODED - 1u - DOC_CRC)   /* 155: the longest body a receiver may see */

static const struct {
    uint8_t type;
    uint8_t size;
    const char *name;
} DOC_TYPES[] = {
    {0x01u, 4u, "HELLO"},       {0x02u, 4u, "HEARTBEAT"}, {0x03u, 1u, "ARM"},
    {0x04u, 126u, "CONFIG"},    {0x05u, 85u, "IMPEDANCE"}, {0x06u, 17u, "CURRENT"},
    {0x07u, 93u, "STANCE_PLAN"}, {0x08u, 45u, "SWING_PLAN"}, {0x81u, 80u, "STATE"},
    {0x82u, 10u, "BOARD_INFO"}, {0x83u, 38u, "CONTACT_EVENT"}, {0x84u, 9u, "PLAN_ACK"},
};
#define DOC_NUM_TYPES (sizeof DOC_TYPES / sizeof DOC_TYPES[0])

/* The plan table (STANCE_PLAN / SWING_PLAN) and the PLAN_ACK result codes. */
#define DOC_PI 3.141592653589793
#define DOC_HALF_PI 1.5707963267948966
#define DOC_STEP_MAX 4294967295LL
enum {
    R_LOADED = 0, R_REPEATED = 1, R_NOT_FINITE = 2, R_BAD_SIDE = 3, R_OMEGA = 4, R_PHASE = 5, R_ANGLE = 6,
    R_GAIN = 7, R_FRACTION = 8, R_STEP_PAST = 9, R_YAW = 10, R_COUNT = 11
};
static const char *const RESULT_NAMES[R_COUNT] = {"LOADED", "REPEATED", "NOT_FINITE", "BAD_SIDE",
                                                  "OMEGA_RANGE", "PHASE_RANGE", "ANGLE_RANGE", "GAIN_RANGE",
                                                  "FRACTION_RANGE", "STEP_PAST", "YAW_RANGE"};
static const char *const CAUSE_NAMES[LLS_BAD_CAUSE_COUNT] = {"cobs", "short", "crc", "version",
                                                             "type", "length", "oversize"};

#define NUM_STANCE_FIELDS 11u
#define NUM_SWING_FIELDS 5u

/* ======================================================================= failures */
enum { T_DECODER = 0, T_PLANS = 1, T_ENCODER = 2, T_BOARD = 3, T_COUNT = 4 };
static const char *const TARGET_NAMES[T_COUNT] = {"decoder", "plans", "encoder", "board"};

static int g_target = -1;                 /* the case under way (for reports) */
static const uint8_t *g_input;
static size_t g_input_length;
static const char *g_artifacts;           /* directory for failing inputs, or NULL */
static unsigned long g_failures;
static unsigned long g_reported;
static unsigned long g_contract;          /* known deviations seen (failures with --strict) */
static int g_strict;
static FILE *g_log;                       /* the summary's stream */
#define MAX_REPORTS 8u

static void print_hex(FILE *out, const uint8_t *data, size_t length)
{
    const size_t shown = length < 2048u ? length : 2048u;
    for (size_t i = 0; i < shown; ++i) {
        fprintf(out, "%02x", data[i]);
    }
    fprintf(out, "%s\n", shown < length ? "..." : "");
}

static void save_input(const char *stem)
{
    if (g_artifacts == NULL || g_input == NULL) {
        return;
    }
    char path[4096];
    snprintf(path, sizeof path, "%s/%s-%s.bin", g_artifacts, stem,
             g_target >= 0 ? TARGET_NAMES[g_target] : "none");
    FILE *f = fopen(path, "wb");
    if (f != NULL) {
        fwrite(g_input, 1, g_input_length, f);
        fclose(f);
        fprintf(g_log, "  saved %s\n", path);
    }
}

static void report(const char *kind, const char *fmt, va_list args, const char *reproducer)
{
    if (g_reported >= MAX_REPORTS) {
        return;
    }
    ++g_reported;
    fprintf(g_log, "%s [%s]: ", kind, g_target >= 0 ? TARGET_NAMES[g_target] : "setup");
    vfprintf(g_log, fmt, args);
    if (reproducer != NULL) {
        fprintf(g_log, "\n  (a minimal case: corpus/%s)\n", reproducer);
        return;
    }
    fprintf(g_log, "\n  input (%zu bytes): ", g_input_length);
    if (g_input != NULL) {
        print_hex(g_log, g_input, g_input_length);
    } else {
        fprintf(g_log, "-\n");
    }
    char stem[32];
    snprintf(stem, sizeof stem, "fail-%lu", g_reported);
    save_input(stem);
}

__attribute__((format(printf, 1, 2))) static void fail(const char *fmt, ...)
{
    ++g_failures;
    va_list args;
    va_start(args, fmt);
    report("FAIL", fmt, args, NULL);
    va_end(args);
}

/* Known deviations, each matched narrowly (anything else is a failure): reported once
 * each and counted, failures only with --strict (they wait for a fix in the firmware).
 *   KNOWN_BODY_LENGTH  framing.c: body_length not 0 after an over-long run ends
 *   KNOWN_ACK_LEG      PLAN_ACK leg 0xFF for a bad leg byte (the docs say the byte received)
 *   KNOWN_NAN_CURRENT  a CONFIG with a step period or a minimum reset / recirculation time
 *                      outside [1e-9, 1e9] s (inf, denormals) is accepted, and the servo
 *                      commands NaN */
enum { KNOWN_BODY_LENGTH, KNOWN_ACK_LEG, KNOWN_NAN_CURRENT, KNOWN_COUNT };
MAYBE_UNUSED static const char *const KNOWN_NAMES[KNOWN_COUNT] = {
    "body_length after an over-long run", "PLAN_ACK leg 0xFF", "NaN current from a CONFIG time outside [1e-9, 1e9] s"};
static const char *const KNOWN_REPRODUCERS[KNOWN_COUNT] = {"dec-edge-valid-then-oversize.bin",
                                                           "board-edge-plan-bad-leg.bin",
                                                           "board-edge-config-inf-min-reset-time.bin"};
static unsigned long g_known[KNOWN_COUNT];

__attribute__((format(printf, 2, 3))) static void known(unsigned which, const char *fmt, ...)
{
    ++g_contract;
    if (g_strict) {
        ++g_failures;
    }
    if (g_known[which]++ > 0u && !g_strict) {
        return;   /* the first one of each is reported */
    }
    va_list args;
    va_start(args, fmt);
    report(g_strict ? "FAIL (known deviation)" : "KNOWN DEVIATION", fmt, args,
           g_strict ? NULL : KNOWN_REPRODUCERS[which]);
    va_end(args);
}

#if !defined(LLS_FUZZ_LIBFUZZER)
/* A sanitizer report (ASan's death callback, or UBSan's abort): the case's bytes. */
static volatile sig_atomic_t g_dying;
static void on_death(void)
{
    if (g_dying) {
        return;
    }
    g_dying = 1;
    fprintf(stderr, "CRASH [%s]: a sanitizer report above; the case's input (%zu bytes): ",
            g_target >= 0 ? TARGET_NAMES[g_target] : "setup", g_input_length);
    if (g_input != NULL) {
        print_hex(stderr, g_input, g_input_length);
    } else {
        fprintf(stderr, "-\n");
    }
    g_log = stderr;
    save_input("crash");
}

static void on_abort(int sig)
{
    on_death();
    signal(sig, SIG_DFL);
    raise(sig);
}
#endif

/* ======================================================================= random numbers */
typedef struct {
    uint64_t s[4];
} rng_t;

static uint64_t splitmix64(uint64_t *x)
{
    uint64_t z = (*x += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

static void rng_seed(rng_t *r, uint64_t seed)
{
    for (unsigned i = 0; i < 4u; ++i) {
        r->s[i] = splitmix64(&seed);
    }
}

static uint64_t rotl(uint64_t x, int k)
{
    return (x << k) | (x >> (64 - k));
}

static uint64_t rnext(rng_t *r)   /* xoshiro256** */
{
    uint64_t *s = r->s;
    const uint64_t result = rotl(s[1] * 5u, 7) * 9u;
    const uint64_t t = s[1] << 17;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = rotl(s[3], 45);
    return result;
}

static uint32_t rbelow(rng_t *r, uint32_t n)   /* uniform in [0, n), n > 0 */
{
    return (uint32_t)(((rnext(r) >> 32) * (uint64_t)n) >> 32);
}

MAYBE_UNUSED static double runit(rng_t *r)   /* [0, 1) */
{
    return (double)(rnext(r) >> 11) * 0x1.0p-53;
}

MAYBE_UNUSED static uint8_t rbyte(rng_t *r)
{
    return (uint8_t)(rnext(r) >> 56);
}

/* ======================================================================= little helpers */
static uint64_t bits_of(double x)
{
    uint64_t b;
    memcpy(&b, &x, sizeof b);
    return b;
}

static double double_of(uint64_t b)
{
    double x;
    memcpy(&x, &b, sizeof x);
    return x;
}

static void put_le(uint8_t *p, uint64_t v, unsigned n)
{
    for (unsigned k = 0; k < n; ++k) {
        p[k] = (uint8_t)(v >> (8u * k));
    }
}

static uint64_t get_le(const uint8_t *data, size_t length, size_t at, unsigned n)   /* 0 past the end */
{
    uint64_t v = 0u;
    for (unsigned k = 0; k < n; ++k) {
        if (at + k < length) {
            v |= (uint64_t)data[at + k] << (8u * k);
        }
    }
    return v;
}

static int64_t int64_of(uint64_t u)
{
    int64_t v;
    memcpy(&v, &u, sizeof v);
    return v;
}

static uint64_t uint64_of(int64_t v)
{
    uint64_t u;
    memcpy(&u, &v, sizeof u);
    return u;
}

static void *xmalloc(size_t n)   /* exact size (0 too): ASan sees a byte past it */
{
    void *p = malloc(n);
    if (p == NULL && n == 0u) {
        p = malloc(1u);
    }
    if (p == NULL) {
        fprintf(stderr, "fuzz_firmware: out of memory\n");
        exit(2);
    }
    return p;
}

/* A heap copy of exactly length bytes (length 0: a 0-byte block, any access is a report). */
static uint8_t *heap_copy(const uint8_t *data, size_t length)
{
    uint8_t *p = malloc(length);
    if (p == NULL && length == 0u) {
        p = malloc(1u);
    }
    if (p == NULL) {
        fprintf(stderr, "fuzz_firmware: out of memory\n");
        exit(2);
    }
    if (length > 0u) {
        memcpy(p, data, length);
    }
    return p;
}

MAYBE_UNUSED static double seconds_now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* ======================================================================= reference codec */
static size_t ref_payload_size(uint8_t type)   /* 0: no such type */
{
    for (size_t i = 0; i < DOC_NUM_TYPES; ++i) {
        if (DOC_TYPES[i].type == type) {
            return DOC_TYPES[i].size;
        }
    }
    return 0u;
}

/* CRC-32/ISO-HDLC bit by bit (poly 0x04C11DB7 reflected, init and xorout 0xFFFFFFFF). */
static uint32_t ref_crc32(const uint8_t *data, size_t length)
{
    uint32_t crc = 0xFFFFFFFFu;
    for (size_t i = 0; i < length; ++i) {
        crc ^= data[i];
        for (int k = 0; k < 8; ++k) {
            crc = (crc & 1u) ? (crc >> 1) ^ 0xEDB88320u : crc >> 1;
        }
    }
    return crc ^ 0xFFFFFFFFu;
}

/* COBS as the `cobs` package writes it: each zero-delimited segment in blocks of at
 * most 254 data bytes; a segment that is the input's last and a multiple of 254
 * long gets no trailing empty block. Returns the encoded length (into out if not NULL). */
static size_t ref_cobs_encode(const uint8_t *src, size_t length, uint8_t *out)
{
    size_t n = 0u, start = 0u;
    for (;;) {
        size_t end = start;
        while (end < length && src[end] != 0u) {
            ++end;
        }
        const int last = end == length;
        size_t pos = start;
        while (end - pos >= 254u) {
            if (out != NULL) {
                out[n] = 0xFFu;
                memcpy(out + n + 1u, src + pos, 254u);
            }
            n += 255u;
            pos += 254u;
        }
        if (pos < end || !last || end == start) {
            if (out != NULL) {
                out[n] = (uint8_t)(end - pos + 1u);
                if (end > pos) {
                    memcpy(out + n + 1u, src + pos, end - pos);
                }
            }
            n += end - pos + 1u;
        }
        if (last) {
            return n;
        }
        start = end + 1u;
    }
}

/* Decode src[0 .. length): 1 and the decoded length (bytes into out if not NULL) if
 * it is a valid COBS encoding, else 0. */
static int ref_cobs_decode(const uint8_t *src, size_t length, uint8_t *out, size_t *decoded)
{
    size_t i = 0u, n = 0u;
    *decoded = 0u;
    while (i < length) {
        const unsigned code = src[i++];
        if (code == 0u || code - 1u > length - i) {
            return 0;
        }
        for (unsigned k = 0; k + 1u < code; ++k) {
            if (src[i] == 0u) {
                return 0;
            }
            if (out != NULL) {
                out[n] = src[i];
            }
            ++n;
            ++i;
        }
        if (code != 0xFFu && i < length) {
            if (out != NULL) {
                out[n] = 0u;
            }
            ++n;
        }
    }
    *decoded = n;
    return 1;
}

/* ======================================================================= the plan rules */
/* A field's accepted interval (docs/serial_protocol.md, STANCE_PLAN / SWING_PLAN) and the
 * PLAN_ACK code naming it. */
typedef struct {
    double lo, hi;
    uint8_t lo_closed, hi_closed;
    uint8_t code;
} rule;

static int rule_holds(const rule *r, double x)   /* x finite */
{
    const int above = r->lo_closed ? x >= r->lo : x > r->lo;
    const int below = r->hi_closed ? x <= r->hi : x < r->hi;
    return above && below;
}

static int finite_bits(double x)   /* exponent not all ones */
{
    return ((bits_of(x) >> 52) & 0x7FFu) != 0x7FFu;
}

/* The stance plan's fields in plan.h's order, and the order they are checked in: the
 * crank PD first (both kinds), then the kind's own fields, the step last. */
enum { S_OMEGA, S_PHASE, S_KP, S_KD, S_RESET, S_YAW_KP, S_YAW_KD, S_YAW_TD, S_YAW_RATE, S_STANCE_TIME, S_COURSE };
enum { W_HIP, W_KP, W_KD, W_FF, W_RECIRC };

static const struct {
    unsigned field;
    rule r;
} STANCE_RULES[] = {
    {S_KP, {0.0, 1000.0, 0, 1, R_GAIN}},
    {S_KD, {0.0, 100.0, 1, 1, R_GAIN}},
    {S_OMEGA, {0.0, 200.0, 0, 1, R_OMEGA}},
    {S_PHASE, {-DOC_PI, DOC_PI, 1, 1, R_PHASE}},
    {S_RESET, {0.0, 1.0, 0, 1, R_FRACTION}},
    {S_YAW_KP, {0.0, 1000.0, 1, 1, R_GAIN}},
    {S_YAW_KD, {0.0, 100.0, 1, 1, R_GAIN}},
    {S_YAW_TD, {-DOC_HALF_PI, DOC_HALF_PI, 1, 1, R_YAW}},
    {S_YAW_RATE, {-50.0, 50.0, 1, 1, R_YAW}},
    {S_STANCE_TIME, {0.0, 2.0, 0, 1, R_YAW}},
    /* course: any finite value */
};

static const rule HIP_LEFT = {0.0, DOC_HALF_PI, 0, 0, R_ANGLE};      /* + left */
static const rule HIP_RIGHT = {-DOC_HALF_PI, 0.0, 0, 0, R_ANGLE};    /* - right */
static const struct {
    unsigned field;
    rule r;
} SWING_RULES[] = {
    {W_KP, {0.0, 1000.0, 0, 1, R_GAIN}},
    {W_KD, {0.0, 100.0, 1, 1, R_GAIN}},
    {W_HIP, {0.0, 0.0, 0, 0, R_ANGLE}},   /* by the side: HIP_LEFT / HIP_RIGHT */
    {W_FF, {0.0, 1.0, 1, 1, R_GAIN}},
    {W_RECIRC, {0.0, 1.0, 0, 1, R_FRACTION}},
};

static void stance_fields(const lls_stance_plan *p, double v[NUM_STANCE_FIELDS])
{
    v[S_OMEGA] = p->omega;
    v[S_PHASE] = p->crank_phase_td;
    v[S_KP] = p->kp;
    v[S_KD] = p->kd;
    v[S_RESET] = p->reset_fraction;
    v[S_YAW_KP] = p->yaw_kp;
    v[S_YAW_KD] = p->yaw_kd;
    v[S_YAW_TD] = p->yaw_td;
    v[S_YAW_RATE] = p->yaw_rate_td;
    v[S_STANCE_TIME] = p->stance_time;
    v[S_COURSE] = p->course;
}

static void set_stance_fields(lls_stance_plan *p, const double v[NUM_STANCE_FIELDS])
{
    p->omega = v[S_OMEGA];
    p->crank_phase_td = v[S_PHASE];
    p->kp = v[S_KP];
    p->kd = v[S_KD];
    p->reset_fraction = v[S_RESET];
    p->yaw_kp = v[S_YAW_KP];
    p->yaw_kd = v[S_YAW_KD];
    p->yaw_td = v[S_YAW_TD];
    p->yaw_rate_td = v[S_YAW_RATE];
    p->stance_time = v[S_STANCE_TIME];
    p->course = v[S_COURSE];
}

static void swing_fields(const lls_swing_plan *p, double v[NUM_SWING_FIELDS])
{
    v[W_HIP] = p->hip_target;
    v[W_KP] = p->kp;
    v[W_KD] = p->kd;
    v[W_FF] = p->inertia_feedforward;
    v[W_RECIRC] = p->recirculation_fraction;
}

static void set_swing_fields(lls_swing_plan *p, const double v[NUM_SWING_FIELDS])
{
    p->hip_target = v[W_HIP];
    p->kp = v[W_KP];
    p->kd = v[W_KD];
    p->inertia_feedforward = v[W_FF];
    p->recirculation_fraction = v[W_RECIRC];
}

/* The verdict of the rules: side, then every field finite, then the step index on the
 * wire's uint32 range, then the fields in the tables' order, then a step already past. */
static unsigned rules_verdict(unsigned kind, uint8_t side, int64_t step, const double *v, int64_t current)
{
    const unsigned n = kind == 0u ? NUM_STANCE_FIELDS : NUM_SWING_FIELDS;
    if (side != 0u && side != 1u) {
        return R_BAD_SIDE;
    }
    for (unsigned i = 0; i < n; ++i) {
        if (!finite_bits(v[i])) {
            return R_NOT_FINITE;
        }
    }
    if (step < 0 || step > DOC_STEP_MAX) {
        return R_STEP_PAST;
    }
    if (kind == 0u) {
        for (size_t i = 0; i < sizeof STANCE_RULES / sizeof STANCE_RULES[0]; ++i) {
            if (!rule_holds(&STANCE_RULES[i].r, v[STANCE_RULES[i].field])) {
                return STANCE_RULES[i].r.code;
            }
        }
    } else {
        for (size_t i = 0; i < sizeof SWING_RULES / sizeof SWING_RULES[0]; ++i) {
            const rule *r = SWING_RULES[i].field == W_HIP ? (side == 0u ? &HIP_LEFT : &HIP_RIGHT)
                                                          : &SWING_RULES[i].r;
            if (!rule_holds(r, v[SWING_RULES[i].field])) {
                return r->code;
            }
        }
    }
    if (step < current) {
        return R_STEP_PAST;
    }
    return R_LOADED;
}

/* plan.h's bounds must be the documented ones. */
static void check_header_bounds(void)
{
    const struct {
        const char *name;
        double header, doc;
    } bounds[] = {
        {"LLS_OMEGA_MAX", LLS_OMEGA_MAX, 200.0},
        {"LLS_GAIN_KP_MAX", LLS_GAIN_KP_MAX, 1000.0},
        {"LLS_GAIN_KD_MAX", LLS_GAIN_KD_MAX, 100.0},
        {"LLS_FEEDFORWARD_MAX", LLS_FEEDFORWARD_MAX, 1.0},
        {"LLS_HIP_TARGET_MAX", LLS_HIP_TARGET_MAX, DOC_HALF_PI},
        {"LLS_YAW_TD_MAX", LLS_YAW_TD_MAX, DOC_HALF_PI},
        {"LLS_YAW_RATE_TD_MAX", LLS_YAW_RATE_TD_MAX, 50.0},
        {"LLS_STANCE_TIME_MAX", LLS_STANCE_TIME_MAX, 2.0},
        {"LLS_STEP_INDEX_MAX", (double)LLS_STEP_INDEX_MAX, (double)DOC_STEP_MAX},
        {"pi / 2", DOC_PI / 2.0, DOC_HALF_PI},
    };
    for (size_t i = 0; i < sizeof bounds / sizeof bounds[0]; ++i) {
        if (bits_of(bounds[i].header) != bits_of(bounds[i].doc)) {
            fail("plan.h's %s is %.17g, docs/serial_protocol.md says %.17g", bounds[i].name, bounds[i].header,
                 bounds[i].doc);
        }
    }
    const int codes[][2] = {
        {LLS_PLAN_LOADED, R_LOADED},       {LLS_PLAN_REPEATED, R_REPEATED},       {LLS_PLAN_NOT_FINITE, R_NOT_FINITE},
        {LLS_PLAN_BAD_SIDE, R_BAD_SIDE},   {LLS_PLAN_OMEGA_RANGE, R_OMEGA},       {LLS_PLAN_PHASE_RANGE, R_PHASE},
        {LLS_PLAN_ANGLE_RANGE, R_ANGLE},   {LLS_PLAN_GAIN_RANGE, R_GAIN},         {LLS_PLAN_FRACTION_RANGE, R_FRACTION},
        {LLS_PLAN_STEP_PAST, R_STEP_PAST}, {LLS_PLAN_YAW_RANGE, R_YAW},           {LLS_PLAN_RESULT_COUNT, R_COUNT},
    };
    for (size_t i = 0; i < sizeof codes / sizeof codes[0]; ++i) {
        if (codes[i][0] != codes[i][1]) {
            fail("plan.h's result code %d is not PLAN_ACK's %d (docs/serial_protocol.md)", codes[i][0], codes[i][1]);
        }
    }
    if (LLS_FRAME_MAX_ENCODED != DOC_MAX_ENCODED || LLS_PROTOCOL_VERSION != DOC_VERSION
        || LLS_HEADER_SIZE != DOC_HEADER || LLS_FRAME_MAX_BODY != DOC_MAX_BODY) {
        fail("framing.h / protocol.h's frame limits are not the documented ones");
    }
    for (size_t i = 0; i < DOC_NUM_TYPES; ++i) {
        if (lls_payload_size(DOC_TYPES[i].type) != DOC_TYPES[i].size) {
            fail("lls_payload_size(%s) is %zu, the documented size %u", DOC_TYPES[i].name,
                 lls_payload_size(DOC_TYPES[i].type), DOC_TYPES[i].size);
        }
    }
}

/* ======================================================================= statistics */
static struct {
    unsigned long cases, bytes, chunks, valid, bad[LLS_BAD_CAUSE_COUNT], wire_plans, feed_calls;
    double seconds;
} g_dec;

static struct {
    unsigned long cases, stance, swing, result[R_COUNT], wire;
    double seconds;
} g_plan;

static struct {
    unsigned long cases, encoded, refused, cobs_encoded, cobs_decoded, cobs_invalid;
    double seconds;
} g_enc;

static struct {
    unsigned long cases, skipped, ops, rx_bytes, rx_frames, plan_frames, acks, acks_loaded, tx_frames, tx_dropped,
        periods, armed_periods, servo_periods, reboots, held_checks, nan_currents;
    double seconds;
} g_board;

static FILE *g_emit;   /* plan records, or NULL */

/* ======================================================================= plan target */
static void emit_plan(unsigned kind, uint8_t side, int64_t step, int64_t current, const double *v, unsigned n,
                      unsigned c_result, unsigned rules_result)
{
    uint8_t rec[108];
    memset(rec, 0, sizeof rec);
    rec[0] = (uint8_t)kind;
    rec[1] = side;
    put_le(rec + 2, uint64_of(step), 8u);
    put_le(rec + 10, uint64_of(current), 8u);
    for (unsigned i = 0; i < n; ++i) {
        put_le(rec + 18 + 8u * i, bits_of(v[i]), 8u);
    }
    rec[106] = (uint8_t)c_result;
    rec[107] = (uint8_t)rules_result;
    if (fwrite(rec, sizeof rec, 1u, g_emit) != 1u) {
        fprintf(stderr, "fuzz_firmware: cannot write the plan records\n");
        exit(2);
    }
}

static const char *result_name(unsigned r)
{
    return r < R_COUNT ? RESULT_NAMES[r] : "?";
}

static void print_fields(char *out, size_t size, const double *v, unsigned n)
{
    size_t used = 0u;
    out[0] = '\0';
    for (unsigned i = 0; i < n && used < size; ++i) {
        const int w = snprintf(out + used, size - used, "%s%.17g", i ? ", " : "", v[i]);
        if (w < 0) {
            return;
        }
        used += (size_t)w;
    }
}

/* The C verdict on one plan against the rules'. */
static unsigned check_verdict(const char *where, unsigned kind, uint8_t side, int64_t step, const double *v,
                              int64_t current, unsigned c_result)
{
    const unsigned n = kind == 0u ? NUM_STANCE_FIELDS : NUM_SWING_FIELDS;
    const unsigned expected = rules_verdict(kind, side, step, v, current);
    if (c_result != expected) {
        char text[1024];
        print_fields(text, sizeof text, v, n);
        fail("%s %s plan (side %u, step %" PRId64 ", current step %" PRId64 ", fields %s): the C validator says "
             "%s, the rules %s%s",
             where, kind == 0u ? "stance" : "swing", side, step, current, text, result_name(c_result),
             result_name(expected),
             c_result == R_LOADED ? " (a plan the model refuses was ACCEPTED)"
                                  : (expected == R_LOADED ? " (a valid plan was refused)" : ""));
    }
    return expected;
}

/* A plan through the wire: pack, frame, decode; the same bits come back (the step mod 2^32). */
static void check_plan_wire(unsigned kind, const lls_stance_plan *st, const lls_swing_plan *sw, int64_t current,
                            uint16_t seq)
{
    lls_message m;
    memset(&m, 0, sizeof m);
    m.type = kind == 0u ? LLS_MSG_STANCE_PLAN : LLS_MSG_SWING_PLAN;
    if (kind == 0u) {
        m.stance_plan = *st;
    } else {
        m.swing_plan = *sw;
    }
    uint8_t frame[LLS_FRAME_MAX_WIRE];
    const size_t size = lls_frame_encode(&m, seq, frame, sizeof frame);
    const size_t expected_size = DOC_HEADER + ref_payload_size(m.type) + DOC_CRC + 1u + 2u;
    if (size != expected_size) {
        fail("lls_frame_encode of a %s plan returned %zu bytes, expected %zu", kind == 0u ? "stance" : "swing",
             size, expected_size);
        return;
    }
    lls_frame_decoder *d = xmalloc(sizeof *d);
    lls_packet *packet = xmalloc(sizeof *packet);
    lls_frame_decoder_init(d, LLS_PROTOCOL_VERSION);
    lls_frame_status status = LLS_FRAME_NONE;
    const size_t used = lls_frame_decoder_feed(d, frame, size, packet, &status);
    if (status != LLS_FRAME_VALID || used != size || packet->message.type != m.type || packet->seq != seq) {
        fail("a %s plan's own frame did not decode (status %d after %zu of %zu bytes)",
             kind == 0u ? "stance" : "swing", (int)status, used, size);
    } else {
        const int64_t wire_step = (int64_t)(uint64_of(kind == 0u ? st->step_index : sw->step_index) & 0xFFFFFFFFu);
        double a[NUM_STANCE_FIELDS], b[NUM_STANCE_FIELDS];
        unsigned n;
        uint8_t side;
        int64_t step;
        unsigned c_result;
        if (kind == 0u) {
            const lls_stance_plan *q = &packet->message.stance_plan;
            stance_fields(st, a);
            stance_fields(q, b);
            n = NUM_STANCE_FIELDS;
            side = q->side;
            step = q->step_index;
            c_result = lls_stance_plan_check(q, current);
            if (q->side != st->side) {
                fail("a stance plan's side byte %u came back as %u", st->side, q->side);
            }
        } else {
            const lls_swing_plan *q = &packet->message.swing_plan;
            swing_fields(sw, a);
            swing_fields(q, b);
            n = NUM_SWING_FIELDS;
            side = q->side;
            step = q->step_index;
            c_result = lls_swing_plan_check(q, current);
            if (q->side != sw->side) {
                fail("a swing plan's side byte %u came back as %u", sw->side, q->side);
            }
        }
        if (step != wire_step) {
            fail("a plan's step index came back as %" PRId64 ", expected %" PRId64 " (mod 2^32)", step, wire_step);
        }
        for (unsigned i = 0; i < n; ++i) {
            if (bits_of(a[i]) != bits_of(b[i])) {
                fail("a plan's field %u came back as %016" PRIx64 ", sent %016" PRIx64, i, bits_of(b[i]),
                     bits_of(a[i]));
            }
        }
        check_verdict("wire", kind, side, step, b, current, c_result);
        ++g_plan.wire;
    }
    free(packet);
    free(d);
}

static void run_plan(const uint8_t *data, size_t length)
{
    const unsigned kind = (unsigned)get_le(data, length, 1u, 1u) & 1u;
    const uint8_t side = (uint8_t)get_le(data, length, 2u, 1u);
    const int64_t step = int64_of(get_le(data, length, 3u, 8u));
    const int64_t current = int64_of(get_le(data, length, 11u, 8u));
    const unsigned n = kind == 0u ? NUM_STANCE_FIELDS : NUM_SWING_FIELDS;
    double v[NUM_STANCE_FIELDS];
    for (unsigned i = 0; i < n; ++i) {
        v[i] = double_of(get_le(data, length, 19u + 8u * i, 8u));
    }
    ++g_plan.cases;
    unsigned c_result;
    int any_nan = 0;
    for (unsigned i = 0; i < n; ++i) {
        any_nan |= isnan(v[i]) ? 1 : 0;
    }
    /* The plan in a heap block of its own size: a read past the struct is a report. */
    if (kind == 0u) {
        lls_stance_plan *p = xmalloc(sizeof *p);
        memset(p, 0, sizeof *p);
        p->side = side;
        p->step_index = step;
        set_stance_fields(p, v);
        c_result = lls_stance_plan_check(p, current);
        ++g_plan.stance;
        /* lls_stance_plan_equal: a plan equals its copy unless a field is NaN; each field counts. */
        lls_stance_plan copy = *p;
        if (lls_stance_plan_equal(p, &copy) != !any_nan) {
            fail("lls_stance_plan_equal(plan, copy of it) is %d with%s a NaN field", lls_stance_plan_equal(p, &copy),
                 any_nan ? "" : "out");
        }
        double w[NUM_STANCE_FIELDS];
        stance_fields(p, w);
        w[(uint64_of(current) >> 3) % NUM_STANCE_FIELDS] = NAN;
        set_stance_fields(&copy, w);
        copy.step_index = p->step_index;
        if (lls_stance_plan_equal(p, &copy)) {
            fail("lls_stance_plan_equal ignores field %u", (unsigned)((uint64_of(current) >> 3) % NUM_STANCE_FIELDS));
        }
        copy = *p;
        copy.step_index = int64_of(uint64_of(copy.step_index) ^ 1u);
        if (lls_stance_plan_equal(p, &copy)) {
            fail("lls_stance_plan_equal ignores the step index");
        }
        check_plan_wire(0u, p, NULL, current, (uint16_t)step);
        free(p);
    } else {
        lls_swing_plan *p = xmalloc(sizeof *p);
        memset(p, 0, sizeof *p);
        p->side = side;
        p->step_index = step;
        set_swing_fields(p, v);
        c_result = lls_swing_plan_check(p, current);
        ++g_plan.swing;
        lls_swing_plan copy = *p;
        if (lls_swing_plan_equal(p, &copy) != !any_nan) {
            fail("lls_swing_plan_equal(plan, copy of it) is %d with%s a NaN field", lls_swing_plan_equal(p, &copy),
                 any_nan ? "" : "out");
        }
        double w[NUM_SWING_FIELDS];
        swing_fields(p, w);
        w[(uint64_of(current) >> 3) % NUM_SWING_FIELDS] = NAN;
        set_swing_fields(&copy, w);
        if (lls_swing_plan_equal(p, &copy)) {
            fail("lls_swing_plan_equal ignores field %u", (unsigned)((uint64_of(current) >> 3) % NUM_SWING_FIELDS));
        }
        copy = *p;
        copy.side = (uint8_t)(copy.side ^ 1u);
        if (lls_swing_plan_equal(p, &copy)) {
            fail("lls_swing_plan_equal ignores the side");
        }
        check_plan_wire(1u, NULL, p, current, (uint16_t)step);
        free(p);
    }
    if (c_result < R_COUNT) {
        ++g_plan.result[c_result];
    }
    const unsigned expected = check_verdict("direct", kind, side, step, v, current, c_result);
    if (g_emit != NULL) {
        emit_plan(kind, side, step, current, v, n, c_result, expected);
    }
}

/* ======================================================================= decoder target */
#define STREAM_CAP 65536u

typedef struct {
    size_t pos;              /* the byte that completes it */
    uint8_t status;          /* LLS_FRAME_VALID / LLS_FRAME_BAD */
    uint8_t cause;           /* lls_bad_cause (BAD) */
    uint8_t version;         /* the version byte seen (cause version) */
    uint8_t at_delimiter;    /* the chunk ended at a delimiter (every cause but oversize) */
    uint16_t body_length;    /* VALID */
    size_t body_offset;      /* VALID: into g_bodies */
} ref_event;

static ref_event g_events[STREAM_CAP / 2u + 2u];
static uint8_t g_bodies[STREAM_CAP];
static size_t g_delims_after_oversize[STREAM_CAP / 2u + 2u];   /* delimiters that end an over-long run */

/* The chunk checks of docs/serial_protocol.md section 2, in order, on a chunk of 1 ..
 * DOC_MAX_ENCODED non-zero bytes. Also runs lls_cobs_decode and, for a chunk with a
 * good CRC, lls_parse_body on exact-size heap copies and compares their results. */
static void ref_chunk(uint8_t version, const uint8_t *chunk, size_t length, ref_event *e, size_t *bodies_used)
{
    uint8_t raw[DOC_MAX_ENCODED];
    size_t n = 0u;
    e->status = LLS_FRAME_BAD;
    e->at_delimiter = 1u;
    const int cobs_ok = ref_cobs_decode(chunk, length, raw, &n);
    {
        /* The C COBS decoder on the same chunk, its capacity length - 1 (cobs.h: always enough). */
        uint8_t *src = heap_copy(chunk, length);
        uint8_t *dst = xmalloc(length - 1u);
        size_t out = 12345u;
        const lls_cobs_result r = lls_cobs_decode(src, length, dst, length - 1u, &out);
        if ((r == LLS_COBS_OK) != cobs_ok) {
            fail("lls_cobs_decode of a %zu-byte chunk: result %d, the reference %s", length, (int)r,
                 cobs_ok ? "decodes it" : "refuses it");
        } else if (cobs_ok && (out != n || (n > 0u && memcmp(dst, raw, n) != 0))) {
            fail("lls_cobs_decode of a %zu-byte chunk: %zu bytes, the reference %zu (or other bytes)", length, out, n);
        } else if (!cobs_ok && out != 0u) {
            fail("lls_cobs_decode failed with *out_length %zu, not 0", out);
        }
        free(dst);
        free(src);
    }
    if (!cobs_ok) {
        e->cause = LLS_BAD_COBS;
        return;
    }
    if (n < DOC_HEADER + DOC_CRC) {
        e->cause = LLS_BAD_SHORT;
        return;
    }
    const size_t body_length = n - DOC_CRC;
    const uint32_t crc = (uint32_t)get_le(raw, n, body_length, 4u);
    if (ref_crc32(raw, body_length) != crc) {
        e->cause = LLS_BAD_CRC;
        return;
    }
    int expected_parse;
    const size_t payload = ref_payload_size(raw[1]);
    if (raw[0] != version) {
        e->cause = LLS_BAD_VERSION;
        e->version = raw[0];
        expected_parse = LLS_PARSE_VERSION;
    } else if (payload == 0u) {
        e->cause = LLS_BAD_TYPE;
        expected_parse = LLS_PARSE_TYPE;
    } else if (body_length - DOC_HEADER != payload) {
        e->cause = LLS_BAD_LENGTH;
        expected_parse = LLS_PARSE_LENGTH;
    } else {
        e->status = LLS_FRAME_VALID;
        e->body_length = (uint16_t)body_length;
        e->body_offset = *bodies_used;
        memcpy(g_bodies + *bodies_used, raw, body_length);
        *bodies_used += body_length;
        expected_parse = LLS_PARSE_OK;
    }
    {
        uint8_t *body = heap_copy(raw, body_length);
        lls_packet *packet = xmalloc(sizeof *packet);
        const lls_parse_result r = lls_parse_body(body, body_length, version, packet);
        if ((int)r != expected_parse) {
            fail("lls_parse_body of a %zu-byte body: result %d, expected %d", body_length, (int)r, expected_parse);
        } else if (packet->version != raw[0] || packet->message.type != raw[1]
                   || packet->seq != (uint16_t)(raw[2] | (raw[3] << 8))) {
            fail("lls_parse_body's header fields are not the body's");
        }
        free(packet);
        free(body);
    }
}

/* The reference decoder on a whole stream: the events, the unfinished tail. */
static size_t ref_stream(uint8_t version, const uint8_t *s, size_t n, size_t *tail_length, int *tail_discarding,
                         size_t *num_oversize_delims)
{
    size_t count = 0u, bodies = 0u, i = 0u, od = 0u;
    *tail_length = 0u;
    *tail_discarding = 0;
    while (i < n) {
        if (s[i] == 0u) {
            ++i;           /* an empty chunk: idle */
            continue;
        }
        const size_t start = i;
        while (i < n && s[i] != 0u) {
            ++i;
        }
        const size_t length = i - start;
        if (length > DOC_MAX_ENCODED) {
            ref_event *e = &g_events[count++];
            memset(e, 0, sizeof *e);
            e->pos = start + DOC_MAX_ENCODED;   /* the first byte too many */
            e->status = LLS_FRAME_BAD;
            e->cause = LLS_BAD_OVERSIZE;
            if (i < n) {
                g_delims_after_oversize[od++] = i;
            } else {
                *tail_discarding = 1;
            }
        } else if (i < n) {
            ref_event *e = &g_events[count++];
            memset(e, 0, sizeof *e);
            e->pos = i;
            ref_chunk(version, s + start, length, e, &bodies);
        } else {
            *tail_length = length;
        }
    }
    *num_oversize_delims = od;
    return count;
}

/* pack(parse(body)) is the body, but for what packing masks (protocol.h): IMPEDANCE /
 * CURRENT's channel mask (payload byte 0) to 4 bits, CONFIG's flags (payload byte 125) to
 * its 3 defined bits. */
static void check_repack(const lls_packet *packet, const uint8_t *body, size_t length)
{
    uint8_t expected[DOC_MAX_ENCODED];
    memcpy(expected, body, length);
    if (body[1] == LLS_MSG_IMPEDANCE || body[1] == LLS_MSG_CURRENT) {
        expected[DOC_HEADER] &= 0x0Fu;
    } else if (body[1] == LLS_MSG_CONFIG) {
        expected[DOC_HEADER + 125u] &= 0x07u;
    }
    uint8_t *out = xmalloc(length);
    const size_t r = lls_pack_body_version(&packet->message, packet->seq, packet->version, out, length);
    if (r != length || memcmp(out, expected, length) != 0) {
        fail("a valid frame's packet (type 0x%02x) packs back to %zu other bytes, not its %zu-byte body", body[1], r,
             length);
    }
    free(out);
    out = xmalloc(length - 1u);
    if (lls_pack_body_version(&packet->message, packet->seq, packet->version, out, length - 1u) != 0u) {
        fail("lls_pack_body_version packed a %zu-byte body into %zu bytes", length, length - 1u);
    }
    free(out);
}

/* A valid plan frame's plan: the validator's verdict against the rules. */
static void check_wire_plan(const lls_packet *packet, unsigned pick)
{
    const lls_message *m = &packet->message;
    if (m->type != LLS_MSG_STANCE_PLAN && m->type != LLS_MSG_SWING_PLAN) {
        return;
    }
    const unsigned kind = m->type == LLS_MSG_STANCE_PLAN ? 0u : 1u;
    const int64_t step = kind == 0u ? m->stance_plan.step_index : m->swing_plan.step_index;
    const int64_t currents[] = {0, step, step + 1, step - 1, 4294967295LL, 4294967296LL};
    const int64_t current = currents[pick % (sizeof currents / sizeof currents[0])];
    double v[NUM_STANCE_FIELDS];
    unsigned c_result;
    uint8_t side;
    if (kind == 0u) {
        stance_fields(&m->stance_plan, v);
        side = m->stance_plan.side;
        c_result = lls_stance_plan_check(&m->stance_plan, current);
    } else {
        swing_fields(&m->swing_plan, v);
        side = m->swing_plan.side;
        c_result = lls_swing_plan_check(&m->swing_plan, current);
    }
    if (step < 0 || step > DOC_STEP_MAX) {
        fail("a decoded plan's step index %" PRId64 " is outside the wire's uint32", step);
    }
    check_verdict("decoded", kind, side, step, v, current, c_result);
    ++g_dec.wire_plans;
}

static void compare_decoders(const lls_frame_decoder *a, const lls_frame_decoder *b, const char *what)
{
    if (a->frames != b->frames || a->bytes != b->bytes || memcmp(a->bad, b->bad, sizeof a->bad) != 0
        || a->last_cause != b->last_cause || a->has_bad_version != b->has_bad_version
        || a->last_bad_version != b->last_bad_version || a->length != b->length || a->discarding != b->discarding
        || a->version != b->version) {
        fail("%s: the decoder fed by lls_frame_decoder_feed ends in another state than the one fed by "
             "lls_frame_decoder_push (frames %u / %u, bytes %u / %u, bad %u / %u, length %u / %u)",
             what, a->frames, b->frames, a->bytes, b->bytes, lls_frame_decoder_bad_total(a),
             lls_frame_decoder_bad_total(b), a->length, b->length);
    }
}

static void run_decoder(const uint8_t *data, size_t length)
{
    const uint8_t version = (uint8_t)get_le(data, length, 1u, 1u);
    const uint8_t flags = (uint8_t)get_le(data, length, 2u, 1u);
    const uint8_t *s = length > 3u ? data + 3 : data + length;
    size_t n = length > 3u ? length - 3u : 0u;
    if (n > STREAM_CAP) {
        n = STREAM_CAP;
    }
    ++g_dec.cases;
    g_dec.bytes += n;

    size_t tail_length = 0u, num_od = 0u;
    int tail_discarding = 0;
    const size_t num_events = ref_stream(version, s, n, &tail_length, &tail_discarding, &num_od);

    /* 1. byte by byte */
    lls_frame_decoder *d = xmalloc(sizeof *d);
    lls_packet *packet = xmalloc(sizeof *packet);
    static lls_packet canary;
    static int canary_made;
    if (!canary_made) {
        memset(&canary, 0xA5, sizeof canary);
        canary_made = 1;
    }
    lls_packet *const push_packet = (flags & 1u) ? NULL : packet;
    memcpy(packet, &canary, sizeof *packet);
    lls_frame_decoder_init(d, version);
    if (d->version != version || d->frames != 0u || d->bytes != 0u || lls_frame_decoder_bad_total(d) != 0u
        || d->length != 0u || d->discarding != 0u || d->has_bad_version != 0u) {
        fail("lls_frame_decoder_init left a non-fresh decoder");
    }
    unsigned long expected_bad[LLS_BAD_CAUSE_COUNT] = {0};
    unsigned long expected_valid = 0u;
    int last_cause = -1, last_version = -1;
    size_t k = 0u, od = 0u;
    for (size_t i = 0; i < n; ++i) {
        const lls_frame_status status = lls_frame_decoder_push(d, s[i], push_packet);
        if (d->length > LLS_FRAME_MAX_ENCODED) {
            fail("the decoder buffered %u bytes, more than %u", d->length, LLS_FRAME_MAX_ENCODED);
        }
        if (od < num_od && g_delims_after_oversize[od] == i) {
            ++od;
            if (d->body_length != 0u) {
                known(KNOWN_BODY_LENGTH,
                      "the delimiter that ends an over-long run leaves body_length %u (framing.h: \"0 once another "
                      "chunk has ended\"; byte %zu)",
                      d->body_length, i);
            }
        }
        if (k < num_events && g_events[k].pos == i) {
            const ref_event *e = &g_events[k++];
            if (status != e->status) {
                fail("byte %zu: status %d, expected %s%s", i, (int)status,
                     e->status == LLS_FRAME_VALID ? "a valid frame" : "a bad frame, cause ",
                     e->status == LLS_FRAME_VALID ? "" : CAUSE_NAMES[e->cause]);
                break;
            }
            if (e->status == LLS_FRAME_BAD) {
                ++expected_bad[e->cause];
                last_cause = e->cause;
                if (d->last_cause != e->cause) {
                    fail("byte %zu: a bad frame of cause %s, expected %s", i,
                         d->last_cause < LLS_BAD_CAUSE_COUNT ? CAUSE_NAMES[d->last_cause] : "?",
                         CAUSE_NAMES[e->cause]);
                    break;
                }
                if (e->cause == LLS_BAD_VERSION) {
                    last_version = e->version;
                    if (!d->has_bad_version || d->last_bad_version != e->version) {
                        fail("byte %zu: a version mismatch (version %u) not remembered (%u, %u)", i, e->version,
                             d->has_bad_version, d->last_bad_version);
                    }
                }
                if (e->at_delimiter && d->body_length != 0u) {
                    fail("byte %zu: body_length %u after a bad frame", i, d->body_length);
                }
                if (push_packet != NULL && memcmp(packet, &canary, sizeof canary) != 0) {
                    fail("byte %zu: lls_frame_decoder_push wrote the packet of a bad frame", i);
                    memcpy(packet, &canary, sizeof *packet);
                }
            } else {
                ++expected_valid;
                const uint8_t *body = g_bodies + e->body_offset;
                if (d->body_length != e->body_length || memcmp(d->body, body, e->body_length) != 0) {
                    fail("byte %zu: a valid frame's body (%u bytes) is not the reference's (%u bytes)", i,
                         d->body_length, e->body_length);
                    break;
                }
                lls_packet local;
                const lls_packet *p = push_packet;
                if (p == NULL) {
                    if (lls_parse_body(body, e->body_length, version, &local) != LLS_PARSE_OK) {
                        fail("byte %zu: lls_parse_body refuses a valid frame's body", i);
                        break;
                    }
                    p = &local;
                } else if (p->version != version || p->message.type != body[1]
                           || p->seq != (uint16_t)(body[2] | (body[3] << 8))) {
                    fail("byte %zu: a valid frame's packet header is not its body's", i);
                    break;
                }
                check_repack(p, body, e->body_length);
                check_wire_plan(p, (unsigned)(flags >> 2) + (unsigned)i);
                memcpy(packet, &canary, sizeof *packet);
            }
        } else if (status != LLS_FRAME_NONE) {
            fail("byte %zu: status %d (cause %s) where the reference completes nothing", i, (int)status,
                 d->last_cause < LLS_BAD_CAUSE_COUNT ? CAUSE_NAMES[d->last_cause] : "?");
            break;
        }
    }
    const int completed = k == num_events;
    if (completed) {
        g_dec.chunks += num_events;
        g_dec.valid += expected_valid;
        for (unsigned c = 0; c < LLS_BAD_CAUSE_COUNT; ++c) {
            g_dec.bad[c] += expected_bad[c];
        }
        int counters_ok = d->bytes == (uint32_t)n && d->frames == (uint32_t)expected_valid;
        unsigned long total = 0u;
        for (unsigned c = 0; c < LLS_BAD_CAUSE_COUNT; ++c) {
            counters_ok = counters_ok && d->bad[c] == (uint32_t)expected_bad[c];
            total += expected_bad[c];
        }
        counters_ok = counters_ok && lls_frame_decoder_bad_total(d) == (uint32_t)total;
        if (!counters_ok) {
            fail("the decoder's counters (bytes %u, frames %u, bad %u) are not the reference's (%zu, %lu, %lu)",
                 d->bytes, d->frames, lls_frame_decoder_bad_total(d), n, expected_valid, total);
        }
        if (last_cause >= 0 && d->last_cause != (uint8_t)last_cause) {
            fail("last_cause %u, expected %d", d->last_cause, last_cause);
        }
        if ((last_version >= 0) != (d->has_bad_version != 0u)
            || (last_version >= 0 && d->last_bad_version != (uint8_t)last_version)) {
            fail("has_bad_version %u / last_bad_version %u, expected %d", d->has_bad_version, d->last_bad_version,
                 last_version);
        }
        if (d->discarding != (tail_discarding ? 1u : 0u) || d->length != (tail_discarding ? 0u : tail_length)) {
            fail("the unfinished tail: discarding %u, length %u; expected %d, %zu", d->discarding, d->length,
                 tail_discarding, tail_discarding ? (size_t)0u : tail_length);
        }
        if (push_packet != NULL && memcmp(packet, &canary, sizeof canary) != 0) {
            fail("lls_frame_decoder_push wrote the packet without a valid frame");
        }
    }

    /* 2. the same stream in pieces, through lls_frame_decoder_feed */
    if (completed) {
        rng_t r;
        rng_seed(&r, ((uint64_t)flags << 32) ^ n);
        lls_frame_decoder *d2 = xmalloc(sizeof *d2);
        lls_packet *const feed_packet = (flags & 2u) ? NULL : packet;
        lls_frame_decoder_init(d2, version);
        size_t pos = 0u, next_valid = 0u;
        while (next_valid < num_events && g_events[next_valid].status != LLS_FRAME_VALID) {
            ++next_valid;
        }
        while (pos < n) {
            const uint32_t choice = rbelow(&r, 8u);
            size_t piece = choice == 0u ? 1u : (choice < 6u ? 1u + rbelow(&r, 48u) : 1u + rbelow(&r, 400u));
            if (piece > n - pos) {
                piece = n - pos;
            }
            /* An exact-size piece: the decoder must not read past it. */
            uint8_t *chunk = heap_copy(s + pos, piece);
            lls_frame_status status = (lls_frame_status)77;
            const size_t used = lls_frame_decoder_feed(d2, chunk, piece, feed_packet, &status);
            free(chunk);
            ++g_dec.feed_calls;
            if (used == 0u || used > piece) {
                fail("lls_frame_decoder_feed consumed %zu of %zu bytes", used, piece);
                break;
            }
            if (status == LLS_FRAME_VALID) {
                if (next_valid >= num_events || g_events[next_valid].pos != pos + used - 1u) {
                    fail("lls_frame_decoder_feed: a valid frame ending at byte %zu, the reference has %s",
                         pos + used - 1u, next_valid >= num_events ? "none" : "another");
                    break;
                }
                const ref_event *e = &g_events[next_valid];
                if (d2->body_length != e->body_length || memcmp(d2->body, g_bodies + e->body_offset, e->body_length)) {
                    fail("lls_frame_decoder_feed: the body of the valid frame ending at byte %zu", pos + used - 1u);
                }
                ++next_valid;
                while (next_valid < num_events && g_events[next_valid].status != LLS_FRAME_VALID) {
                    ++next_valid;
                }
            } else if (status != LLS_FRAME_NONE) {
                fail("lls_frame_decoder_feed: status %d", (int)status);
                break;
            } else if (used != piece) {
                fail("lls_frame_decoder_feed stopped after %zu of %zu bytes without a valid frame", used, piece);
                break;
            }
            pos += used;
        }
        if (pos == n) {
            if (next_valid != num_events) {
                fail("lls_frame_decoder_feed missed a valid frame (ending at byte %zu)", g_events[next_valid].pos);
            }
            compare_decoders(d2, d, "feed vs push");
        }
        free(d2);
    }

    /* 3. after a reset, a frame without its leading delimiter decodes */
    if (completed) {
        const lls_frame_decoder before = *d;
        lls_frame_decoder_reset(d);
        if (d->length != 0u || d->discarding != 0u || d->frames != before.frames || d->bytes != before.bytes
            || memcmp(d->bad, before.bad, sizeof d->bad) != 0) {
            fail("lls_frame_decoder_reset: length %u, discarding %u, or the counters changed", d->length,
                 d->discarding);
        }
        lls_message m;
        memset(&m, 0, sizeof m);
        m.type = LLS_MSG_HEARTBEAT;
        m.heartbeat.host_time_us = 0xC0FFEE00u + flags;
        uint8_t frame[LLS_FRAME_MAX_WIRE];
        const uint16_t seq = (uint16_t)(n * 7u);
        const size_t size = lls_frame_encode_version(&m, seq, version, frame, sizeof frame);
        if (size != 4u + 4u + 4u + 1u + 2u) {
            fail("lls_frame_encode_version(HEARTBEAT) returned %zu bytes", size);
        } else {
            lls_frame_status status = LLS_FRAME_NONE;
            size_t i = 1u;   /* its leading delimiter left out */
            for (; i < size; ++i) {
                status = lls_frame_decoder_push(d, frame[i], packet);
                if (status != LLS_FRAME_NONE) {
                    break;
                }
            }
            if (status != LLS_FRAME_VALID || i != size - 1u || packet->message.type != LLS_MSG_HEARTBEAT
                || packet->seq != seq || packet->message.heartbeat.host_time_us != m.heartbeat.host_time_us) {
                fail("after lls_frame_decoder_reset a HEARTBEAT frame did not decode (status %d at byte %zu of %zu)",
                     (int)status, i, size);
            }
        }
    }
    free(packet);
    free(d);
}

/* ======================================================================= encoder target */
static void run_encoder(const uint8_t *data, size_t length)
{
    const unsigned cap_byte = (unsigned)get_le(data, length, 1u, 1u);
    const unsigned mode_byte = (unsigned)get_le(data, length, 2u, 1u);
    const uint8_t *in = length > 3u ? data + 3 : data + length;
    const size_t n = length > 3u ? length - 3u : 0u;
    ++g_enc.cases;
    switch (mode_byte & 3u) {
    case 0: {   /* lls_frame_encode_body */
        const size_t capacity = cap_byte;
        uint8_t *body = heap_copy(in, n);
        uint8_t *out = xmalloc(capacity);
        const size_t size = lls_frame_encode_body(body, n, out, capacity);
        const size_t needed = n + DOC_CRC + 1u + 2u;   /* COBS of < 254 bytes: one code byte more */
        if (n > DOC_MAX_BODY || capacity < needed) {
            if (size != 0u) {
                fail("lls_frame_encode_body of %zu bytes into %zu returned %zu, expected a refusal", n, capacity, size);
            }
            ++g_enc.refused;
        } else if (size != needed) {
            fail("lls_frame_encode_body of %zu bytes returned %zu, expected %zu", n, size, needed);
        } else {
            uint8_t raw[DOC_MAX_ENCODED];
            size_t m = 0u;
            int zero_inside = 0;
            for (size_t i = 1; i + 1u < size; ++i) {
                zero_inside |= out[i] == 0u;
            }
            if (out[0] != 0u || out[size - 1u] != 0u || zero_inside || !ref_cobs_decode(out + 1, size - 2u, raw, &m)
                || m != n + DOC_CRC || (n > 0u && memcmp(raw, in, n) != 0)
                || (uint32_t)get_le(raw, m, n, 4u) != ref_crc32(in, n)) {
                fail("lls_frame_encode_body of %zu bytes: not 0x00 | COBS(body | CRC-32 LE) | 0x00", n);
            }
            ++g_enc.encoded;
        }
        free(out);
        free(body);
        break;
    }
    case 1: {   /* lls_frame_encode of a message of any type, fields from the bytes */
        lls_message m;
        memset(&m, 0, sizeof m);
        m.type = DOC_TYPES[(n > 0u ? in[0] : 0u) % DOC_NUM_TYPES].type;
        const size_t room = sizeof m - offsetof(lls_message, hello);
        if (n > 1u) {
            memcpy(&m.hello, in + 1, n - 1u < room ? n - 1u : room);
        }
        const uint16_t seq = (uint16_t)(mode_byte * 257u);
        const size_t needed = DOC_HEADER + ref_payload_size(m.type) + DOC_CRC + 1u + 2u;
        const size_t capacity = needed + (cap_byte % 5u) - 2u;   /* needed - 2 .. needed + 2 */
        uint8_t *out = xmalloc(capacity);
        const size_t size = lls_frame_encode(&m, seq, out, capacity);
        if (capacity < needed) {
            if (size != 0u) {
                fail("lls_frame_encode of a %zu-byte frame into %zu bytes returned %zu", needed, capacity, size);
            }
            ++g_enc.refused;
        } else if (size != needed) {
            fail("lls_frame_encode of a type 0x%02x message returned %zu bytes, expected %zu", m.type, size, needed);
        } else {
            uint8_t body[LLS_MAX_BODY];
            const size_t body_length = lls_pack_body(&m, seq, body, sizeof body);
            uint8_t raw[DOC_MAX_ENCODED];
            size_t k = 0u;
            if (body_length + 7u != needed || !ref_cobs_decode(out + 1, size - 2u, raw, &k) || k != body_length + 4u
                || memcmp(raw, body, body_length) != 0
                || (uint32_t)get_le(raw, k, body_length, 4u) != ref_crc32(body, body_length)) {
                fail("lls_frame_encode of a type 0x%02x message is not the frame of lls_pack_body's body", m.type);
            }
            ++g_enc.encoded;
        }
        free(out);
        {
            /* fewer bytes than a header: refused by both directions */
            const size_t tiny = (size_t)cap_byte % DOC_HEADER;
            uint8_t *small = xmalloc(tiny);
            if (lls_pack_body(&m, seq, small, tiny) != 0u) {
                fail("lls_pack_body wrote a body into %zu bytes", tiny);
            }
            free(small);
            uint8_t *body = heap_copy(in, n < tiny ? n : tiny);
            lls_packet *packet = xmalloc(sizeof *packet);
            if (lls_parse_body(body, n < tiny ? n : tiny, LLS_PROTOCOL_VERSION, packet) != LLS_PARSE_SHORT) {
                fail("lls_parse_body of %zu bytes is not SHORT", n < tiny ? n : tiny);
            }
            free(packet);
            free(body);
        }
        break;
    }
    case 2: {   /* lls_cobs_encode into the exact size, one byte less, or more; then back */
        const size_t exact = ref_cobs_encode(in, n, NULL);
        const size_t bound = lls_cobs_max_encoded_length(n);
        if (exact > bound) {
            fail("COBS of %zu bytes takes %zu bytes, lls_cobs_max_encoded_length says %zu", n, exact, bound);
        }
        /* exact - 1 .. exact + 2, or (1 in 4) anything up to exact: a capacity that ends mid-input */
        const size_t capacity = (mode_byte >> 2) % 4u == 0u ? (exact * cap_byte) / 256u : exact + (cap_byte % 4u) - 1u;
        uint8_t *src = heap_copy(in, n);
        uint8_t *out = xmalloc(capacity);
        uint8_t *expected = xmalloc(exact);
        ref_cobs_encode(in, n, expected);
        size_t size = 999u;
        const lls_cobs_result r = lls_cobs_encode(n > 0u ? src : NULL, n, out, capacity, &size);
        if (capacity < exact) {
            if (r != LLS_COBS_CAPACITY || size != 0u) {
                fail("lls_cobs_encode of %zu bytes into %zu (needs %zu): result %d, length %zu", n, capacity, exact,
                     (int)r, size);
            }
        } else if (r != LLS_COBS_OK || size != exact || memcmp(out, expected, exact) != 0) {
            fail("lls_cobs_encode of %zu bytes: result %d, %zu bytes, not the cobs package's %zu", n, (int)r, size,
                 exact);
        } else {
            ++g_enc.cobs_encoded;
            /* and back, into exactly n bytes and into n - 1 */
            uint8_t *back = xmalloc(n);
            size_t m = 0u;
            if (lls_cobs_decode(out, size, back, n, &m) != LLS_COBS_OK || m != n
                || (n > 0u && memcmp(back, in, n) != 0)) {
                fail("lls_cobs_decode(lls_cobs_encode(%zu bytes)) is not the input", n);
            }
            free(back);
            if (n > 0u) {
                back = xmalloc(n - 1u);
                if (lls_cobs_decode(out, size, back, n - 1u, &m) != LLS_COBS_CAPACITY || m != 0u) {
                    fail("lls_cobs_decode of %zu bytes into %zu did not say CAPACITY", n, n - 1u);
                }
                free(back);
            }
        }
        free(expected);
        free(out);
        free(src);
        break;
    }
    default: {   /* lls_cobs_decode of any bytes */
        size_t decoded = 0u;
        const int valid = ref_cobs_decode(in, n, NULL, &decoded);
        const size_t capacity = valid ? decoded + (cap_byte % 3u) - (decoded > 0u ? 1u : 0u) : (size_t)cap_byte * 4u;
        uint8_t *src = heap_copy(in, n);
        uint8_t *out = xmalloc(capacity);
        size_t size = 999u;
        const lls_cobs_result r = lls_cobs_decode(src, n, out, capacity, &size);
        if (valid) {
            const lls_cobs_result want = capacity >= decoded ? LLS_COBS_OK : LLS_COBS_CAPACITY;
            if (r != want || size != (r == LLS_COBS_OK ? decoded : 0u)) {
                fail("lls_cobs_decode of a valid %zu-byte encoding (%zu decoded) into %zu: result %d, length %zu", n,
                     decoded, capacity, (int)r, size);
            }
            ++g_enc.cobs_decoded;
        } else {
            if (r == LLS_COBS_OK || size != 0u) {
                fail("lls_cobs_decode accepted an invalid %zu-byte encoding (result %d, length %zu)", n, (int)r, size);
            }
            ++g_enc.cobs_invalid;
        }
        free(out);
        free(src);
        break;
    }
    }
}

/* ======================================================================= board target */
#if defined(LLS_FUZZ_BOARD)
/* Case bytes after the target byte: [1] flags (bit 0: a gyro, bit 1: no event repeats,
 * bit 2: a STATE every period, bits 3-7: the boot time), then operations to the end:
 *   0x00-0x7F  receive the next op + 1 bytes (lls_board_receive_bytes, an exact-size block)
 *   0x80-0xBF  (op & 0x3F) + 1 control periods of 1 ms; then 3 bytes: the contact pattern
 *              (bits 0-1 the feet, bits 2-7 the half period of a gait [4 ms]; 0xFF random
 *              feet), the crank speed (int8 counts per period), the gyro (int8 x 0.05 rad/s)
 *   0xC0-0xCF  lls_board_tx_take into an exact block of ((op & 0x0F) + 1)^2 x 8 bytes (8 .. 2048)
 *   0xD0-0xDF  lls_board_tx_peek, then lls_board_tx_consume of (op & 0x0F) x 16 + 1 bytes
 *   0xE0-0xFE  time passes: (op - 0xDF) x 20 ms (the host watchdog)
 *   0xFF       reboot (lls_board_boot again)
 * Checked: the board decodes exactly what a shadow frame decoder fed the same bytes
 * decodes (return values, rx counters by cause); every byte the board sends is a valid
 * frame of a board -> host type, numbered +1 each (a gap only for frames counted as
 * dropped); each PLAN_ACK answers a plan frame received (its seq, kind, step) with the
 * rules' verdict (LOADED, REPEATED or STEP_PAST for a plan the rules accept); every
 * plan the board holds is one it received that the rules accept; a disarmed board
 * commands zero current, an armed one at most the CONFIG's limit. */
#define BOARD_ACKS 512u
typedef struct {
    uint16_t seq;
    uint8_t kind, side;
    uint32_t step;
    uint8_t r0;   /* the rules' verdict against stance 0 */
} expected_ack;

#define BOARD_HELD 64u
typedef struct {
    /* the plans received that the rules accept, per kind and leg (a ring of the latest) */
    lls_stance_plan stance[LLS_NUM_SIDES][BOARD_HELD];
    lls_swing_plan swing[LLS_NUM_SIDES][BOARD_HELD];
    unsigned n_stance[LLS_NUM_SIDES], n_swing[LLS_NUM_SIDES];
    expected_ack acks[BOARD_ACKS];
    unsigned ack_head, ack_count;
    lls_frame_decoder shadow;   /* the host's frames, decoded beside the board */
    lls_frame_decoder tx;       /* the board's frames, as the host decodes them */
    uint16_t tx_seq;            /* the last one seen */
    uint32_t dropped_seen;      /* tx_dropped_frames accounted for */
    double limit[LLS_NUM_MOTORS];
} board_shadow;

static int same_stance(const lls_stance_plan *a, const lls_stance_plan *b)   /* field by field, bit for bit */
{
    double x[NUM_STANCE_FIELDS], y[NUM_STANCE_FIELDS];
    stance_fields(a, x);
    stance_fields(b, y);
    return a->side == b->side && a->step_index == b->step_index && memcmp(x, y, sizeof x) == 0;
}

static int same_swing(const lls_swing_plan *a, const lls_swing_plan *b)
{
    double x[NUM_SWING_FIELDS], y[NUM_SWING_FIELDS];
    swing_fields(a, x);
    swing_fields(b, y);
    return a->side == b->side && a->step_index == b->step_index && memcmp(x, y, sizeof x) == 0;
}

static void shadow_reset(board_shadow *sh)
{
    memset(sh, 0, sizeof *sh);
    lls_frame_decoder_init(&sh->shadow, LLS_PROTOCOL_VERSION);
    lls_frame_decoder_init(&sh->tx, LLS_PROTOCOL_VERSION);
}

static int is_board_type(uint8_t t)
{
    return t == LLS_MSG_STATE || t == LLS_MSG_BOARD_INFO || t == LLS_MSG_CONTACT_EVENT || t == LLS_MSG_PLAN_ACK;
}

/* The board's TX bytes through the host's decoder. */
static void board_tx_check(board_shadow *sh, const lls_board *b, const uint8_t *bytes, size_t n)
{
    lls_packet packet;
    lls_board_counters c;
    lls_board_get_counters(b, &c);
    for (size_t i = 0; i < n; ++i) {
        const lls_frame_status st = lls_frame_decoder_push(&sh->tx, bytes[i], &packet);
        if (st == LLS_FRAME_BAD) {
            fail("the board sent a bad frame (cause %s)", CAUSE_NAMES[sh->tx.last_cause % LLS_BAD_CAUSE_COUNT]);
            continue;
        }
        if (st != LLS_FRAME_VALID) {
            continue;
        }
        ++g_board.tx_frames;
        if (!is_board_type(packet.message.type)) {
            fail("the board sent a frame of type 0x%02x, not a board -> host type", packet.message.type);
        }
        const uint16_t gap = (uint16_t)(packet.seq - (uint16_t)(sh->tx_seq + 1u));
        if (gap != 0u) {
            if ((uint32_t)gap > c.tx_dropped_frames - sh->dropped_seen) {
                fail("the board's frame numbers jump from %u to %u with %u frames counted as dropped", sh->tx_seq,
                     packet.seq, c.tx_dropped_frames - sh->dropped_seen);
            } else {
                sh->dropped_seen += gap;
            }
        }
        sh->tx_seq = packet.seq;
        if (packet.message.type != LLS_MSG_PLAN_ACK) {
            continue;
        }
        const lls_plan_ack_msg *a = &packet.message.plan_ack;
        ++g_board.acks;
        /* the answered plan: the oldest expected one with its seq, kind and step (those before it lost) */
        unsigned k = 0u;
        while (k < sh->ack_count) {
            const expected_ack *e = &sh->acks[(sh->ack_head + k) % BOARD_ACKS];
            if (e->seq == a->seq && e->kind == a->kind && e->step == a->step_index) {
                break;
            }
            ++k;
        }
        if (k == sh->ack_count) {
            fail("a PLAN_ACK (seq %u, kind %u, step %u) answers no plan frame received", a->seq, a->kind,
                 a->step_index);
            continue;
        }
        const expected_ack e = sh->acks[(sh->ack_head + k) % BOARD_ACKS];
        sh->ack_head = (sh->ack_head + k + 1u) % BOARD_ACKS;
        sh->ack_count -= k + 1u;
        /* docs/serial_protocol.md PLAN_ACK: the leg, 0 or 1, or 0xFF for any other byte received. */
        if (a->leg != (e.side < LLS_NUM_SIDES ? e.side : 0xFFu)) {
            fail("a PLAN_ACK's leg byte is %u for the plan's leg byte %u", a->leg, e.side);
        }
        const int ok = e.r0 == R_LOADED ? (a->result == R_LOADED || a->result == R_REPEATED || a->result == R_STEP_PAST)
                                        : a->result == e.r0;
        if (!ok) {
            fail("a PLAN_ACK says %s for a %s plan the rules call %s%s", result_name(a->result),
                 e.kind == 0u ? "stance" : "swing", result_name(e.r0),
                 a->result == R_LOADED ? " (a plan the model refuses was ACCEPTED)" : "");
        }
        g_board.acks_loaded += a->result == R_LOADED;
    }
}

static void board_drain_all(board_shadow *sh, lls_board *b)
{
    uint8_t out[LLS_BOARD_TX_CAPACITY];
    const size_t n = lls_board_tx_take(b, out, sizeof out);
    board_tx_check(sh, b, out, n);
    if (lls_board_tx_pending(b) != 0u) {
        fail("lls_board_tx_take of the ring's capacity left %zu bytes", lls_board_tx_pending(b));
    }
}

/* Every plan the board holds is one it received that the rules accept. */
static void board_held_check(const board_shadow *sh, const lls_board *b)
{
    for (unsigned side = 0; side < LLS_NUM_SIDES; ++side) {
        lls_stance_plan sp;
        lls_swing_plan wp;
        double v[NUM_STANCE_FIELDS];
        if (lls_board_held_stance_plan(b, side, &sp)) {
            stance_fields(&sp, v);
            int found = 0;
            for (unsigned k = 0; k < sh->n_stance[side] && k < BOARD_HELD && !found; ++k) {
                found = same_stance(&sh->stance[side][k], &sp);
            }
            if (sp.side != side || rules_verdict(0u, sp.side, sp.step_index, v, 0) != R_LOADED || !found) {
                fail("the board holds a stance plan for leg %u that %s", side,
                     found ? "the rules refuse (a plan the model refuses was ACCEPTED)" : "it never received valid");
            }
        }
        if (lls_board_held_swing_plan(b, side, &wp)) {
            swing_fields(&wp, v);
            int found = 0;
            for (unsigned k = 0; k < sh->n_swing[side] && k < BOARD_HELD && !found; ++k) {
                found = same_swing(&sh->swing[side][k], &wp);
            }
            if (wp.side != side || rules_verdict(1u, wp.side, wp.step_index, v, 0) != R_LOADED || !found) {
                fail("the board holds a swing plan for leg %u that %s", side,
                     found ? "the rules refuse (a plan the model refuses was ACCEPTED)" : "it never received valid");
            }
        }
        ++g_board.held_checks;
    }
}

static void board_receive(board_shadow *sh, lls_board *b, const uint8_t *bytes, size_t n, double now)
{
    /* the shadow first: what the board must decode */
    uint32_t expected = 0u;
    lls_packet packet;
    for (size_t i = 0; i < n; ++i) {
        if (lls_frame_decoder_push(&sh->shadow, bytes[i], &packet) != LLS_FRAME_VALID) {
            continue;
        }
        ++expected;
        const lls_message *m = &packet.message;
        if (m->type == LLS_MSG_CONFIG) {
            for (unsigned k = 0; k < LLS_NUM_MOTORS; ++k) {   /* the largest limit any CONFIG set */
                const double limit = (double)m->config.motors[k].current_limit;
                if (limit > sh->limit[k]) {
                    sh->limit[k] = limit;
                }
            }
        }
        if (m->type != LLS_MSG_STANCE_PLAN && m->type != LLS_MSG_SWING_PLAN) {
            continue;
        }
        ++g_board.plan_frames;
        const unsigned kind = m->type == LLS_MSG_STANCE_PLAN ? 0u : 1u;
        const uint8_t side = kind == 0u ? m->stance_plan.side : m->swing_plan.side;
        const int64_t step = kind == 0u ? m->stance_plan.step_index : m->swing_plan.step_index;
        double v[NUM_STANCE_FIELDS];
        if (kind == 0u) {
            stance_fields(&m->stance_plan, v);
        } else {
            swing_fields(&m->swing_plan, v);
        }
        const unsigned r0 = rules_verdict(kind, side, step, v, 0);
        if (sh->ack_count == BOARD_ACKS) {   /* the oldest expectation goes */
            sh->ack_head = (sh->ack_head + 1u) % BOARD_ACKS;
            --sh->ack_count;
        }
        sh->acks[(sh->ack_head + sh->ack_count++) % BOARD_ACKS] =
            (expected_ack){packet.seq, (uint8_t)kind, side, (uint32_t)step, (uint8_t)r0};
        if (r0 == R_LOADED) {
            if (kind == 0u) {
                sh->stance[side][sh->n_stance[side]++ % BOARD_HELD] = m->stance_plan;
            } else {
                sh->swing[side][sh->n_swing[side]++ % BOARD_HELD] = m->swing_plan;
            }
        }
    }
    uint8_t *copy = heap_copy(bytes, n);
    const uint32_t frames = lls_board_receive_bytes(b, copy, n, now);
    free(copy);
    g_board.rx_bytes += n;
    g_board.rx_frames += frames;
    if (frames != expected) {
        fail("lls_board_receive_bytes of %zu bytes returned %u valid frames, a frame decoder finds %u", n, frames,
             expected);
    }
    lls_board_counters c;
    lls_board_get_counters(b, &c);
    if (c.rx_bytes != sh->shadow.bytes || c.rx_frames != sh->shadow.frames
        || memcmp(c.rx_bad_cause, sh->shadow.bad, sizeof c.rx_bad_cause) != 0
        || c.rx_bad_frames < lls_frame_decoder_bad_total(&sh->shadow)) {
        fail("the board's rx counters (bytes %u, frames %u, bad %u) are not a frame decoder's (%u, %u, %u)",
             c.rx_bytes, c.rx_frames, c.rx_bad_frames, sh->shadow.bytes, sh->shadow.frames,
             lls_frame_decoder_bad_total(&sh->shadow));
    }
}

/* A CONFIG time the servo's arithmetic survives: in [1e-9, 1e9] s. */
static int sane_time(double t)
{
    return t >= 1e-9 && t <= 1e9;
}

static void board_control(board_shadow *sh, lls_board *b, unsigned periods, uint8_t pattern, int8_t speed,
                          int8_t gyro, int has_gyro, double *now, int32_t counts[LLS_NUM_MOTORS], uint64_t *tick)
{
    double *current = xmalloc(LLS_NUM_MOTORS * sizeof *current);
    double *torque = xmalloc(LLS_NUM_MOTORS * sizeof *torque);
    const unsigned half = 4u * ((pattern >> 2) + 1u);
    for (unsigned p = 0; p < periods; ++p) {
        uint8_t contacts[LLS_NUM_SIDES];
        if (pattern == 0xFFu) {
            contacts[0] = (uint8_t)((*tick * 2654435761u) >> 31 & 1u);
            contacts[1] = (uint8_t)((*tick * 40503u) >> 15 & 1u);
        } else {
            const unsigned phase = (unsigned)((*tick / half) & 1u);
            contacts[0] = (uint8_t)(((pattern & 1u) ^ phase) & 1u);
            contacts[1] = (uint8_t)((((pattern >> 1) & 1u) ^ phase ^ 1u) & 1u);
        }
        counts[LLS_LEFT_CRANK] += speed;
        counts[LLS_RIGHT_CRANK] += speed;
        counts[LLS_LEFT_HIP] = (int32_t)(((int64_t)(*tick % 200u) - 100) * (speed / 4));
        counts[LLS_RIGHT_HIP] = -counts[LLS_LEFT_HIP];
        const double yaw_rate = gyro == INT8_MIN ? (double)NAN : 0.05 * (double)gyro;
        lls_board_control(b, *now, counts, contacts, (uint8_t)has_gyro, yaw_rate, current, torque);
        lls_board_status st;
        lls_board_get_status(b, &st);
        ++g_board.periods;
        g_board.armed_periods += st.armed;
        g_board.servo_periods += st.servo_running;
        for (unsigned i = 0; i < LLS_NUM_MOTORS; ++i) {
            if (!st.armed && (current[i] != 0.0 || torque[i] != 0.0)) {
                fail("a disarmed board commands %.17g A (%.17g N m) on channel %u", current[i], torque[i], i);
            }
            if (isnan(current[i])) {
                ++g_board.nan_currents;
                const lls_config_msg *cfg = lls_board_config(b);
                if (cfg != NULL && st.servo_running
                    && !(sane_time(cfg->servo.crank.min_reset_time)
                         && sane_time(cfg->servo.swing.min_recirculation_time) && sane_time(cfg->servo.step_period))) {
                    known(KNOWN_NAN_CURRENT,
                          "channel %u commands a NaN current: the CONFIG in force (accepted) has step_period %g, "
                          "min_reset_time %g, min_recirculation_time %g (lls_servo_config_check tests > 0 only: "
                          "omega reset_time / 3 overflows, or a ramp of inf rad/s times 0 s)",
                          i, cfg->servo.step_period, cfg->servo.crank.min_reset_time,
                          cfg->servo.swing.min_recirculation_time);
                } else {
                    fail("channel %u commands a NaN current (armed %u, servo %u, streaming 0x%x)", i, st.armed,
                         st.servo_running, st.streaming);
                }
            } else if (fabs(current[i]) > sh->limit[i]) {
                fail("channel %u commands %.17g A, more than any CONFIG's limit (%.17g A)", i, current[i],
                     sh->limit[i]);
            }
        }
        *now += 0.001;
        *tick += 1u;
        if (lls_board_tx_pending(b) > LLS_BOARD_TX_CAPACITY) {
            fail("the TX ring holds %zu bytes, more than its %u", lls_board_tx_pending(b), LLS_BOARD_TX_CAPACITY);
        }
    }
    free(torque);
    free(current);
}

static void run_board(const uint8_t *data, size_t length)
{
    const uint8_t flags = (uint8_t)get_le(data, length, 1u, 1u);
    lls_board_params params;
    lls_board_default_params(&params);
    if (flags & 2u) {
        params.event_repeats = 0u;
    }
    if (flags & 4u) {
        params.state_decimation = 1u;
    }
    double now = 100.0 * (double)(flags >> 3);
    lls_board *b = calloc(1u, sizeof *b);   /* all zero before the first boot (board.h) */
    board_shadow *sh = calloc(1u, sizeof *sh);
    if (b == NULL || sh == NULL) {
        fprintf(stderr, "fuzz_firmware: out of memory\n");
        exit(2);
    }
    ++g_board.cases;
    shadow_reset(sh);
    if (lls_board_boot(b, &params, now) != LLS_BOARD_OK) {
        fail("lls_board_boot refused the default params");
    }
    int32_t counts[LLS_NUM_MOTORS] = {0, 0, 0, 0};
    uint64_t tick = 0u;
    size_t at = 2u;
    while (at < length) {
        const uint8_t op = data[at++];
        ++g_board.ops;
        if (op < 0x80u) {
            size_t n = (size_t)op + 1u;
            if (n > length - at) {
                n = length - at;
            }
            board_receive(sh, b, data + at, n, now);
            at += n;
            board_held_check(sh, b);
        } else if (op < 0xC0u) {
            const uint8_t pattern = (uint8_t)get_le(data, length, at, 1u);
            const int8_t speed = (int8_t)get_le(data, length, at + 1u, 1u);
            const int8_t gyro = (int8_t)get_le(data, length, at + 2u, 1u);
            at += 3u;
            board_control(sh, b, (op & 0x3Fu) + 1u, pattern, speed, gyro, flags & 1u, &now, counts, &tick);
            board_held_check(sh, b);
        } else if (op < 0xD0u) {
            const size_t capacity = ((size_t)(op & 0x0Fu) + 1u) * ((size_t)(op & 0x0Fu) + 1u) * 8u;
            uint8_t *out = xmalloc(capacity);
            const size_t before = lls_board_tx_pending(b);
            const size_t n = lls_board_tx_take(b, out, capacity);
            if (n != (before < capacity ? before : capacity) || lls_board_tx_pending(b) != before - n) {
                fail("lls_board_tx_take(%zu) of %zu pending took %zu, left %zu", capacity, before, n,
                     lls_board_tx_pending(b));
            }
            board_tx_check(sh, b, out, n);
            free(out);
        } else if (op < 0xE0u) {
            const uint8_t *run = NULL;
            const size_t before = lls_board_tx_pending(b);
            const size_t n = lls_board_tx_peek(b, &run);
            const size_t want = (size_t)(op & 0x0Fu) * 16u + 1u;
            if (n > before || (before > 0u && n == 0u)) {
                fail("lls_board_tx_peek: a run of %zu bytes with %zu pending", n, before);
            }
            const size_t used = n < want ? n : want;
            uint8_t *copy = heap_copy(run, used);   /* exactly the run's bytes are readable in the ring */
            lls_board_tx_consume(b, used);
            board_tx_check(sh, b, copy, used);
            free(copy);
            if (lls_board_tx_pending(b) != before - used) {
                fail("lls_board_tx_consume(%zu) of %zu pending left %zu", used, before, lls_board_tx_pending(b));
            }
        } else if (op < 0xFFu) {
            now += 0.02 * (double)(op - 0xDFu);
        } else {
            board_drain_all(sh, b);
            lls_board_boot(b, &params, now);
            ++g_board.reboots;
            shadow_reset(sh);
            board_held_check(sh, b);
        }
    }
    board_drain_all(sh, b);
    lls_board_counters c;
    lls_board_get_counters(b, &c);
    g_board.tx_dropped += c.tx_dropped_frames;
    free(sh);
    free(b);
}
#endif

/* ======================================================================= one case */
static void run_input(const uint8_t *data, size_t length)
{
    if (length == 0u) {
        return;
    }
    g_input = data;
    g_input_length = length;
    g_target = data[0] % T_COUNT;
    switch (g_target) {
    case T_DECODER: run_decoder(data, length); break;
    case T_PLANS: run_plan(data, length); break;
    case T_ENCODER: run_encoder(data, length); break;
    default:
#if defined(LLS_FUZZ_BOARD)
        run_board(data, length);
#else
        ++g_board.skipped;   /* a board case, and no board built in */
#endif
        break;
    }
    g_target = -1;
    g_input = NULL;
    g_input_length = 0u;
}

#if defined(LLS_FUZZ_LIBFUZZER)
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (g_log == NULL) {
        g_log = stderr;
        check_header_bounds();
    }
    run_input(data, size);
    if (g_failures > 0u) {
        abort();
    }
    return 0;
}
#else

/* ======================================================================= generators */
typedef struct {
    uint8_t b[STREAM_CAP];
    size_t n;
} buf_t;

#define GEN_CAP 4096u   /* generated streams stay below this */

static void buf_append(buf_t *b, const uint8_t *p, size_t n)
{
    if (n > GEN_CAP - b->n) {
        n = GEN_CAP - b->n;
    }
    memcpy(b->b + b->n, p, n);
    b->n += n;
}

static void buf_insert(buf_t *b, size_t at, const uint8_t *p, size_t n)
{
    if (at > b->n) {
        at = b->n;
    }
    if (n > GEN_CAP - b->n) {
        n = GEN_CAP - b->n;
    }
    memmove(b->b + at + n, b->b + at, b->n - at);
    memcpy(b->b + at, p, n);
    b->n += n;
}

static void buf_delete(buf_t *b, size_t at, size_t n)
{
    if (at >= b->n) {
        return;
    }
    if (n > b->n - at) {
        n = b->n - at;
    }
    memmove(b->b + at, b->b + at + n, b->n - at - n);
    b->n -= n;
}

/* ---- field values ---- */
typedef struct {
    double lo, hi;
    uint8_t lo_closed, hi_closed, unbounded;
} gspec;

static double gen_tiny(rng_t *r)   /* a positive magnitude from 1 down through the denormals */
{
    const double x = ldexp(1.0 + runit(r), -(int)rbelow(r, 1080u));
    return x > 0.0 ? x : DBL_TRUE_MIN;
}

static double gen_valid(rng_t *r, const gspec *g)
{
    if (g->unbounded) {
        switch (rbelow(r, 8u)) {
        case 0: return (rbelow(r, 2u) ? -1.0 : 1.0) * DBL_MAX;
        case 1: return (rbelow(r, 2u) ? -1.0 : 1.0) * 1e300;
        case 2: return (rbelow(r, 2u) ? -1.0 : 1.0) * gen_tiny(r);
        case 3: return -0.0;
        default: return -100.0 + 200.0 * runit(r);
        }
    }
    const double lo = g->lo, hi = g->hi;
    double x;
    switch (rbelow(r, 10u)) {
    case 0: case 1: case 2: case 3: case 4: x = lo + (hi - lo) * runit(r); break;
    case 5: x = lo + (hi - lo) * gen_tiny(r); break;
    case 6: x = hi - (hi - lo) * gen_tiny(r); break;
    case 7:
        x = g->lo_closed ? lo : (g->hi_closed ? hi : 0.5 * (lo + hi));
        if (x == 0.0 && rbelow(r, 2u)) {
            x = -0.0;    /* a closed bound at 0: -0.0 is in too */
        }
        break;
    case 8: x = nextafter(lo, hi); break;
    default: x = nextafter(hi, lo); break;
    }
    if (x <= lo && !g->lo_closed) {
        x = nextafter(lo, hi);
    }
    if (x >= hi && !g->hi_closed) {
        x = nextafter(hi, lo);
    }
    return x;
}

static double gen_any(rng_t *r, const gspec *g)
{
    const double sign = rbelow(r, 2u) ? -1.0 : 1.0;
    switch (rbelow(r, 16u)) {
    case 0: case 1: case 2: case 3: return gen_valid(r, g);
    case 4: case 5: case 6: {   /* a bound, its mirror image or 0, exactly or one ulp either side */
        const double points[] = {g->lo, g->hi, -g->lo, -g->hi, 0.0, DOC_PI, DOC_HALF_PI};
        const double b = g->unbounded ? points[4u + rbelow(r, 3u)] * sign : points[rbelow(r, 7u)];
        switch (rbelow(r, 4u)) {
        case 0: return nextafter(b, -INFINITY);
        case 1: return nextafter(b, INFINITY);
        case 2: return b == 0.0 ? -0.0 : b;
        default: return b;
        }
    }
    case 7: {
        const uint64_t nans[] = {0x7FF8000000000000ull, 0xFFF8000000000000ull, 0x7FF0000000000001ull,
                                 0x7FF8000000000001ull, 0xFFFFFFFFFFFFFFFFull, 0x7FF4000000000000ull};
        if (rbelow(r, 3u) == 0u) {
            return double_of(0x7FF0000000000000ull | (rnext(r) & 0x800FFFFFFFFFFFFFull) | 1u);
        }
        return double_of(nans[rbelow(r, 6u)]);
    }
    case 8: return sign * (double)INFINITY;
    case 9: {
        const double huge[] = {DBL_MAX, 1e300, 1e20, 4294967296.0, 1e6};
        return sign * (rbelow(r, 2u) ? huge[rbelow(r, 5u)] : ldexp(1.0 + runit(r), 10 + (int)rbelow(r, 1013u)));
    }
    case 10: {
        switch (rbelow(r, 5u)) {
        case 0: return sign * DBL_TRUE_MIN;
        case 1: return sign * DBL_MIN;
        case 2: return sign * nextafter(DBL_MIN, 0.0);
        default: return sign * double_of(rnext(r) & 0x000FFFFFFFFFFFFFull);
        }
    }
    case 11: case 12: {
        const double lo = g->unbounded ? -100.0 : g->lo, hi = g->unbounded ? 100.0 : g->hi;
        const double w = hi - lo;
        return lo - w + 3.0 * w * runit(r);
    }
    case 13: return double_of(rnext(r));
    case 14: {
        const double small[] = {-3.0, -2.0, -1.0, -0.5, 0.0, 0.5, 1.0, 2.0, 3.0};
        return small[rbelow(r, 9u)];
    }
    default: return -gen_valid(r, g);
    }
}

static const gspec STANCE_GEN[NUM_STANCE_FIELDS] = {
    [S_OMEGA] = {0.0, 200.0, 0, 1, 0},          [S_PHASE] = {-DOC_PI, DOC_PI, 1, 1, 0},
    [S_KP] = {0.0, 1000.0, 0, 1, 0},            [S_KD] = {0.0, 100.0, 1, 1, 0},
    [S_RESET] = {0.0, 1.0, 0, 1, 0},            [S_YAW_KP] = {0.0, 1000.0, 1, 1, 0},
    [S_YAW_KD] = {0.0, 100.0, 1, 1, 0},         [S_YAW_TD] = {-DOC_HALF_PI, DOC_HALF_PI, 1, 1, 0},
    [S_YAW_RATE] = {-50.0, 50.0, 1, 1, 0},      [S_STANCE_TIME] = {0.0, 2.0, 0, 1, 0},
    [S_COURSE] = {-100.0, 100.0, 1, 1, 1},
};
static const gspec SWING_GEN[NUM_SWING_FIELDS] = {
    [W_HIP] = {0.0, DOC_HALF_PI, 0, 0, 0},      /* the left leg's; negated for the right */
    [W_KP] = {0.0, 1000.0, 0, 1, 0},            [W_KD] = {0.0, 100.0, 1, 1, 0},
    [W_FF] = {0.0, 1.0, 1, 1, 0},               [W_RECIRC] = {0.0, 1.0, 0, 1, 0},
};

static int64_t gen_step(rng_t *r)
{
    const int64_t edges[] = {0, 1, 2, -1, -2, 2147483647LL, 2147483648LL, 4294967294LL, 4294967295LL,
                             4294967296LL, 4294967297LL, -4294967296LL, INT64_MAX, INT64_MIN, INT64_MAX - 1,
                             INT64_MIN + 1};
    switch (rbelow(r, 10u)) {
    case 0: case 1: case 2: case 3: return (int64_t)rbelow(r, 41u);
    case 4: case 5: return (int64_t)(rnext(r) >> 32);
    case 6: case 7: return edges[rbelow(r, (uint32_t)(sizeof edges / sizeof edges[0]))];
    case 8: return 4294967296LL + (int64_t)rbelow(r, 5u) - 3;
    default: return int64_of(rnext(r));
    }
}

static int64_t gen_current(rng_t *r, int64_t step)
{
    const int64_t edges[] = {0, -1, 4294967295LL, 4294967296LL, INT64_MAX, INT64_MIN};
    switch (rbelow(r, 10u)) {
    case 0: case 1: case 2: case 3: return (int64_t)rbelow(r, 41u);
    case 4: return step;
    case 5: return step == INT64_MIN ? step : step - 1;
    case 6: return step == INT64_MAX ? step : step + 1;
    case 7: case 8: return edges[rbelow(r, 6u)];
    default: return int64_of(rnext(r));
    }
}

static uint8_t gen_side(rng_t *r)
{
    if (rbelow(r, 10u) != 0u) {
        return (uint8_t)rbelow(r, 2u);
    }
    const uint8_t bad[] = {2u, 3u, 0x7Fu, 0x80u, 0xFEu, 0xFFu};
    return rbelow(r, 2u) ? bad[rbelow(r, 6u)] : (uint8_t)(2u + rbelow(r, 254u));
}

/* A plan's fields: all valid (30 %), one field anything (40 %), two to four (20 %), all (10 %). */
static void gen_plan_fields(rng_t *r, unsigned kind, uint8_t side, double *v)
{
    const unsigned n = kind == 0u ? NUM_STANCE_FIELDS : NUM_SWING_FIELDS;
    const gspec *specs = kind == 0u ? STANCE_GEN : SWING_GEN;
    const unsigned mode = rbelow(r, 10u);
    unsigned wild = mode < 3u ? 0u : (mode < 7u ? 1u : (mode < 9u ? 2u + rbelow(r, 3u) : n));
    unsigned mask = 0u;
    while (wild > 0u && mask != (1u << n) - 1u) {
        mask |= 1u << rbelow(r, n);
        --wild;
    }
    for (unsigned i = 0; i < n; ++i) {
        v[i] = (mask >> i) & 1u ? gen_any(r, &specs[i]) : gen_valid(r, &specs[i]);
    }
    if (kind == 1u && (side == 1u || (side > 1u && rbelow(r, 2u)))) {
        v[W_HIP] = -v[W_HIP];   /* the right leg's target is negative */
    }
}

static size_t gen_plan_input(rng_t *r, uint8_t *out)
{
    const unsigned kind = rbelow(r, 2u);
    const uint8_t side = gen_side(r);
    const int64_t step = gen_step(r);
    const int64_t current = gen_current(r, step);
    double v[NUM_STANCE_FIELDS];
    gen_plan_fields(r, kind, side, v);
    const unsigned n = kind == 0u ? NUM_STANCE_FIELDS : NUM_SWING_FIELDS;
    out[0] = T_PLANS;
    out[1] = (uint8_t)(kind | (rbyte(r) & 0xFEu));
    out[2] = side;
    put_le(out + 3, uint64_of(step), 8u);
    put_le(out + 11, uint64_of(current), 8u);
    for (unsigned i = 0; i < n; ++i) {
        put_le(out + 19 + 8u * i, bits_of(v[i]), 8u);
    }
    return 19u + 8u * n;
}

/* ---- messages and frames ---- */
static void gen_message(rng_t *r, lls_message *m)
{
    memset(m, 0, sizeof *m);
    m->type = DOC_TYPES[rbelow(r, (uint32_t)DOC_NUM_TYPES)].type;
    uint8_t *fields = (uint8_t *)&m->hello;
    const size_t room = sizeof *m - offsetof(lls_message, hello);
    const unsigned style = rbelow(r, 8u);
    if (style < 2u) {
        memset(fields, style == 0u ? 0x00 : 0xFF, room);
    } else {
        for (size_t i = 0; i < room; i += 8u) {
            const uint64_t x = rnext(r);
            memcpy(fields + i, &x, room - i < 8u ? room - i : 8u);
        }
    }
    if (style >= 5u && (m->type == LLS_MSG_STANCE_PLAN || m->type == LLS_MSG_SWING_PLAN)) {
        /* a plan that mostly validates, so decoded plans reach LOADED too */
        const unsigned kind = m->type == LLS_MSG_STANCE_PLAN ? 0u : 1u;
        double v[NUM_STANCE_FIELDS];
        const uint8_t side = gen_side(r);
        gen_plan_fields(r, kind, side, v);
        if (kind == 0u) {
            m->stance_plan.side = side;
            m->stance_plan.step_index = (int64_t)rbelow(r, 41u);
            set_stance_fields(&m->stance_plan, v);
        } else {
            m->swing_plan.side = side;
            m->swing_plan.step_index = (int64_t)rbelow(r, 41u);
            set_swing_fields(&m->swing_plan, v);
        }
    }
}

/* One frame (both delimiters): a valid message (70 %), else a body with a correct CRC
 * that is bad for the receiver (version, type, length, short). */
static size_t gen_frame(rng_t *r, uint8_t *out)
{
    lls_message m;
    gen_message(r, &m);
    const uint16_t seq = (uint16_t)rnext(r);
    if (rbelow(r, 10u) < 7u) {
        const uint8_t version = rbelow(r, 10u) == 0u ? rbyte(r) : (uint8_t)LLS_PROTOCOL_VERSION;
        return lls_frame_encode_version(&m, seq, version, out, LLS_FRAME_MAX_WIRE);
    }
    uint8_t body[DOC_MAX_BODY + 8u];
    size_t n = lls_pack_body(&m, seq, body, sizeof body);
    switch (rbelow(r, 6u)) {
    case 0: body[0] = rbyte(r); break;                                   /* version */
    case 1: body[1] = rbyte(r); break;                                   /* type */
    case 2: body[1] = DOC_TYPES[rbelow(r, (uint32_t)DOC_NUM_TYPES)].type; break;   /* another type's length */
    case 3: n = rbelow(r, (uint32_t)n + 1u); break;                     /* truncated (short below 4) */
    case 4:                                                              /* extended up to the longest */
        while (n < DOC_MAX_BODY && rbelow(r, 8u) != 0u) {
            body[n++] = rbyte(r);
        }
        break;
    default:                                                             /* any body */
        n = rbelow(r, DOC_MAX_BODY + 1u);
        for (size_t i = 0; i < n; ++i) {
            body[i] = rbyte(r);
        }
        break;
    }
    return lls_frame_encode_body(body, n, out, LLS_FRAME_MAX_WIRE);
}

static void gen_random_bytes(rng_t *r, uint8_t *p, size_t n, unsigned zero_in)   /* zero_in: 1 / P(0x00), 0 none */
{
    uint64_t x = 0u;
    for (size_t i = 0; i < n; ++i) {
        if (i % 8u == 0u) {
            x = rnext(r);
        }
        uint8_t b = (uint8_t)(x >> (8u * (i % 8u)));
        if (zero_in == 0u) {
            b = b == 0u ? 1u : b;
        } else {
            b = rbelow(r, zero_in) == 0u ? 0u : (b == 0u ? 0x5Au : b);
        }
        p[i] = b;
    }
}

enum {
    K_VALID, K_FLIP, K_INSERT, K_DELETE, K_TRUNCATE, K_SPLICE, K_ZEROS, K_LONG_RUN, K_RANDOM, K_OVERWRITE,
    K_DUPLICATE, K_NO_DELIMITERS, K_BAD_BODY, K_COUNT
};
static const char *const KIND_NAMES[K_COUNT] = {"valid", "flip", "insert", "delete", "truncate", "splice",
                                                "zeros", "longrun", "random", "overwrite", "duplicate",
                                                "nodelim", "badbody"};

static void mutate(rng_t *r, buf_t *b, unsigned kind)
{
    uint8_t tmp[1024];
    const size_t at = b->n > 0u ? rbelow(r, (uint32_t)b->n + 1u) : 0u;
    switch (kind) {
    case K_FLIP: {
        const unsigned flips = 1u + rbelow(r, 8u);
        for (unsigned i = 0; i < flips && b->n > 0u; ++i) {
            const uint32_t bit = rbelow(r, (uint32_t)(8u * b->n));
            b->b[bit / 8u] ^= (uint8_t)(1u << (bit % 8u));
        }
        break;
    }
    case K_INSERT: {
        const size_t n = 1u + rbelow(r, 4u);
        gen_random_bytes(r, tmp, n, rbelow(r, 2u) ? 4u : 0u);
        buf_insert(b, at, tmp, n);
        break;
    }
    case K_DELETE: buf_delete(b, at, 1u + rbelow(r, 4u)); break;
    case K_TRUNCATE: b->n = at; break;
    case K_SPLICE: {   /* a prefix of this stream, then the tail of another frame */
        uint8_t other[LLS_FRAME_MAX_WIRE];
        const size_t n = gen_frame(r, other);
        const size_t from = n > 0u ? rbelow(r, (uint32_t)n) : 0u;
        b->n = at;
        buf_append(b, other + from, n - from);
        break;
    }
    case K_ZEROS: {
        const size_t n = 1u + rbelow(r, 20u);
        memset(tmp, 0, n);
        buf_insert(b, at, tmp, n);
        break;
    }
    case K_LONG_RUN: {   /* past the longest frame without a delimiter */
        const size_t n = rbelow(r, 4u) == 0u ? DOC_MAX_ENCODED - 2u + rbelow(r, 5u) : 150u + rbelow(r, 700u);
        gen_random_bytes(r, tmp, n, 0u);
        buf_insert(b, at, tmp, n);
        break;
    }
    case K_RANDOM: {
        const unsigned zero_in[] = {0u, 256u, 16u, 2u, 64u};
        b->n = 0u;
        const size_t n = rbelow(r, 700u);
        gen_random_bytes(r, tmp, n, zero_in[rbelow(r, 5u)]);
        buf_append(b, tmp, n);
        break;
    }
    case K_OVERWRITE: {
        const unsigned count = 1u + rbelow(r, 4u);
        for (unsigned i = 0; i < count && b->n > 0u; ++i) {
            b->b[rbelow(r, (uint32_t)b->n)] = rbelow(r, 3u) == 0u ? 0u : rbyte(r);
        }
        break;
    }
    case K_DUPLICATE: {
        if (b->n == 0u) {
            break;
        }
        const size_t from = rbelow(r, (uint32_t)b->n);
        size_t n = 1u + rbelow(r, 200u);
        if (n > b->n - from) {
            n = b->n - from;
        }
        memcpy(tmp, b->b + from, n);
        buf_insert(b, at, tmp, n);
        break;
    }
    case K_NO_DELIMITERS: {   /* frames run together: their delimiters dropped over a stretch */
        const size_t end = at + rbelow(r, 400u);
        size_t w = at;
        for (size_t i = at; i < b->n; ++i) {
            if (!(i < end && b->b[i] == 0u)) {
                b->b[w++] = b->b[i];
            }
        }
        b->n = w;
        break;
    }
    default: break;
    }
}

static size_t gen_decoder_input(rng_t *r, uint8_t *out, unsigned *kind_out)
{
    static buf_t b;
    b.n = 0u;
    const unsigned kind = rbelow(r, K_COUNT);
    const unsigned frames = 1u + rbelow(r, 4u);
    for (unsigned f = 0; f < frames; ++f) {
        uint8_t frame[LLS_FRAME_MAX_WIRE];
        size_t n;
        if (kind == K_BAD_BODY || rbelow(r, 8u) == 0u) {
            n = gen_frame(r, frame);
        } else {
            lls_message m;
            gen_message(r, &m);
            n = lls_frame_encode(&m, (uint16_t)rnext(r), frame, sizeof frame);
        }
        if (rbelow(r, 10u) == 0u) {   /* noise before it */
            uint8_t noise[32];
            const size_t k = 1u + rbelow(r, 32u);
            gen_random_bytes(r, noise, k, rbelow(r, 2u) ? 0u : 8u);
            buf_append(&b, noise, k);
        }
        /* frames share a delimiter (30 %) */
        const size_t skip = (b.n > 0u && b.b[b.n - 1u] == 0u && rbelow(r, 10u) < 3u) ? 1u : 0u;
        buf_append(&b, frame + skip, n - skip);
    }
    if (kind != K_VALID && kind != K_BAD_BODY) {
        const unsigned times = 1u + (rbelow(r, 4u) == 0u ? rbelow(r, 3u) : 0u);
        for (unsigned t = 0; t < times; ++t) {
            mutate(r, &b, kind);
        }
    }
    if (rbelow(r, 5u) == 0u) {   /* and sometimes a mutation of another kind */
        mutate(r, &b, 1u + rbelow(r, K_COUNT - 1u));
    }
    if (rbelow(r, 4u) == 0u) {   /* a good frame after it all: it must decode */
        lls_message m;
        gen_message(r, &m);
        uint8_t frame[LLS_FRAME_MAX_WIRE];
        const size_t n = lls_frame_encode(&m, (uint16_t)rnext(r), frame, sizeof frame);
        buf_append(&b, frame, n);
    }
    out[0] = T_DECODER;
    out[1] = rbelow(r, 10u) == 0u ? rbyte(r) : (uint8_t)LLS_PROTOCOL_VERSION;
    out[2] = rbyte(r);
    memcpy(out + 3, b.b, b.n);
    *kind_out = kind;
    return 3u + b.n;
}

static size_t gen_encoder_input(rng_t *r, uint8_t *out)
{
    const unsigned mode = rbelow(r, 4u);
    size_t n;
    switch (mode) {
    case 0: n = rbelow(r, 10u) == 0u ? DOC_MAX_BODY - 3u + rbelow(r, 8u) : rbelow(r, DOC_MAX_BODY + 10u); break;
    case 1: n = 1u + rbelow(r, 200u); break;
    default: n = rbelow(r, 4u) == 0u ? 250u + rbelow(r, 800u) : rbelow(r, 300u); break;
    }
    out[0] = T_ENCODER;
    if (mode == 0u && rbelow(r, 8u) != 0u) {   /* capacity around what the body needs */
        const int c = (int)n + 7 + (int)rbelow(r, 7u) - 3;
        out[1] = (uint8_t)(c < 0 ? 0 : (c > 255 ? 255 : c));
    } else if (mode == 0u) {                  /* or next to nothing */
        out[1] = (uint8_t)rbelow(r, 4u);
    } else {
        out[1] = rbyte(r);
    }
    out[2] = (uint8_t)(mode | (rbyte(r) & 0xFCu));
    const unsigned zero_in[] = {0u, 0u, 256u, 16u, 2u};
    gen_random_bytes(r, out + 3, n, zero_in[rbelow(r, 5u)]);
    if (mode == 3u && rbelow(r, 2u)) {   /* a valid encoding, perhaps damaged */
        uint8_t raw[1100];
        const size_t k = rbelow(r, 600u);
        gen_random_bytes(r, raw, k, rbelow(r, 2u) ? 0u : 8u);
        n = ref_cobs_encode(raw, k, out + 3);
        if (rbelow(r, 3u) == 0u && n > 0u) {
            out[3 + rbelow(r, (uint32_t)n)] = rbyte(r);
        }
    }
    return 3u + n;
}

#if defined(LLS_FUZZ_BOARD)
/* A CONFIG the board accepts (80 %), else one field off. */
static void gen_config(rng_t *r, lls_message *m)
{
    memset(m, 0, sizeof *m);
    m->type = LLS_MSG_CONFIG;
    lls_config_msg *c = &m->config;
    const uint16_t watchdogs[] = {200u, 200u, 0u, 50u, 1000u, 65535u};
    c->watchdog_ms = watchdogs[rbelow(r, 6u)];
    c->state_decimation = (uint16_t)(1u + rbelow(r, 10u));
    for (unsigned i = 0; i < LLS_NUM_MOTORS; ++i) {
        c->motors[i].counts_per_rev = 1024u + rbelow(r, 8192u);
        c->motors[i].gear_ratio = (float)(1.0 + 49.0 * runit(r));
        c->motors[i].current_limit = (float)(12.0 * runit(r));
        c->motors[i].torque_gain = (float)(0.01 + runit(r));
    }
    lls_servo_config *sv = &c->servo;
    sv->l0 = 0.14;
    sv->l_dev = 0.015;
    sv->step_period = 0.16;
    sv->crank.min_reset_time = 0.04;
    sv->crank.reset_profile = (uint8_t)rbelow(r, 2u);
    sv->crank.adapt_stance_time = (uint8_t)rbelow(r, 2u);
    sv->crank.stance_time_weight = 0.5;
    sv->swing.min_recirculation_time = 0.04;
    sv->swing.adapt_stance_time = (uint8_t)rbelow(r, 2u);
    sv->swing.stance_time_weight = 0.5;
    sv->debounce_samples = 1u + rbelow(r, 4u);
    if (rbelow(r, 5u) == 0u) {
        const gspec any = {0.0, 1.0, 0, 1, 0};
        switch (rbelow(r, 10u)) {
        case 0: sv->l0 = gen_any(r, &any); break;
        case 1: sv->l_dev = gen_any(r, &any); break;
        case 2: sv->step_period = gen_any(r, &any); break;
        case 3: sv->crank.min_reset_time = gen_any(r, &any); break;
        case 4: sv->swing.min_recirculation_time = gen_any(r, &any); break;
        case 5: sv->crank.stance_time_weight = gen_any(r, &any); break;
        case 6: sv->debounce_samples = rbelow(r, 2u) ? 0u : 255u; break;
        case 7: c->state_decimation = rbelow(r, 2u) ? 0u : (uint16_t)(1000u + rbelow(r, 3u)); break;
        case 8: c->motors[rbelow(r, 4u)].gear_ratio = (float)gen_any(r, &any); break;
        default: c->motors[rbelow(r, 4u)].current_limit = (float)gen_any(r, &any); break;
        }
    }
}

/* A host frame of a session (or, rarely, a board -> host one). */
static size_t gen_host_frame(rng_t *r, uint8_t *out, uint16_t *seq, uint32_t step_hint)
{
    lls_message m;
    memset(&m, 0, sizeof m);
    const unsigned pick = rbelow(r, 100u);
    if (pick < 25u) {
        m.type = LLS_MSG_HEARTBEAT;
        m.heartbeat.host_time_us = (uint32_t)rnext(r);
    } else if (pick < 62u) {
        const unsigned kind = rbelow(r, 2u);
        double v[NUM_STANCE_FIELDS];
        const uint8_t side = gen_side(r);
        gen_plan_fields(r, kind, side, v);
        const int64_t step = rbelow(r, 8u) == 0u ? (int64_t)(rnext(r) >> 32)
                                                 : (int64_t)step_hint + (int64_t)rbelow(r, 4u) - 1;
        m.type = kind == 0u ? LLS_MSG_STANCE_PLAN : LLS_MSG_SWING_PLAN;
        if (kind == 0u) {
            m.stance_plan.side = side;
            m.stance_plan.step_index = step < 0 ? 0 : step;
            set_stance_fields(&m.stance_plan, v);
            if (rbelow(r, 3u) == 0u) {   /* a yaw hold */
                m.stance_plan.yaw_kp = 2.0 * runit(r);
                m.stance_plan.yaw_kd = 0.1 * runit(r);
            }
        } else {
            m.swing_plan.side = side;
            m.swing_plan.step_index = step < 0 ? 0 : step;
            set_swing_fields(&m.swing_plan, v);
        }
    } else if (pick < 70u) {
        gen_config(r, &m);
    } else if (pick < 80u) {
        m.type = LLS_MSG_ARM;
        m.arm.action = rbelow(r, 10u) < 7u ? LLS_ARM_ARM : (rbelow(r, 2u) ? LLS_ARM_DISARM : rbyte(r));
    } else if (pick < 84u) {
        m.type = LLS_MSG_HELLO;
        m.hello.host_time_us = (uint32_t)rnext(r);
    } else if (pick < 92u) {
        gen_message(r, &m);
        m.type = LLS_MSG_IMPEDANCE;
        if (rbelow(r, 2u)) {   /* mostly finite, non-negative gains */
            for (unsigned i = 0; i < LLS_NUM_MOTORS; ++i) {
                m.impedance.position[i] = (float)(runit(r) - 0.5);
                m.impedance.velocity[i] = (float)(runit(r) - 0.5);
                m.impedance.effort[i] = (float)(runit(r) - 0.5);
                m.impedance.kp[i] = (float)(10.0 * runit(r));
                m.impedance.kd[i] = (float)runit(r);
            }
        }
    } else if (pick < 97u) {
        gen_message(r, &m);
        m.type = LLS_MSG_CURRENT;
        if (rbelow(r, 2u)) {
            for (unsigned i = 0; i < LLS_NUM_MOTORS; ++i) {
                m.current.current[i] = (float)(20.0 * runit(r) - 10.0);
            }
        }
    } else {
        gen_message(r, &m);   /* any type, a board -> host one included */
    }
    *seq = (uint16_t)(*seq + 1u);
    return lls_frame_encode(&m, *seq, out, LLS_FRAME_MAX_WIRE);
}

/* A session: boot, frames in pieces (sometimes damaged), control periods, drains. */
static size_t gen_board_input(rng_t *r, uint8_t *out)
{
    size_t n = 0u;
    out[n++] = T_BOARD;
    out[n++] = (uint8_t)(rbyte(r) & (rbelow(r, 8u) == 0u ? 0xFFu : 0xFBu));   /* a STATE every period: 1 in 8 */
    uint16_t seq = (uint16_t)rnext(r);
    uint32_t step_hint = 0u;
    static buf_t b;
    /* the usual start: CONFIG, the four plans of step 0, ARM */
    b.n = 0u;
    if (rbelow(r, 4u) != 0u) {
        uint8_t frame[LLS_FRAME_MAX_WIRE];
        lls_message m;
        gen_config(r, &m);
        seq = (uint16_t)(seq + 1u);
        buf_append(&b, frame, lls_frame_encode(&m, seq, frame, sizeof frame));
        for (unsigned k = 0; k < 4u; ++k) {
            double v[NUM_STANCE_FIELDS];
            const unsigned kind = k / 2u;
            const uint8_t side = (uint8_t)(k % 2u);
            memset(&m, 0, sizeof m);
            const gspec *specs = kind == 0u ? STANCE_GEN : SWING_GEN;
            for (unsigned i = 0; i < (kind == 0u ? NUM_STANCE_FIELDS : NUM_SWING_FIELDS); ++i) {
                v[i] = gen_valid(r, &specs[i]);
            }
            if (kind == 1u && side == 1u) {
                v[W_HIP] = -v[W_HIP];
            }
            m.type = kind == 0u ? LLS_MSG_STANCE_PLAN : LLS_MSG_SWING_PLAN;
            if (kind == 0u) {
                m.stance_plan.side = side;
                set_stance_fields(&m.stance_plan, v);
            } else {
                m.swing_plan.side = side;
                set_swing_fields(&m.swing_plan, v);
            }
            seq = (uint16_t)(seq + 1u);
            buf_append(&b, frame, lls_frame_encode(&m, seq, frame, sizeof frame));
        }
        memset(&m, 0, sizeof m);
        m.type = LLS_MSG_ARM;
        m.arm.action = LLS_ARM_ARM;
        seq = (uint16_t)(seq + 1u);
        buf_append(&b, frame, lls_frame_encode(&m, seq, frame, sizeof frame));
    }
    const unsigned ops = 4u + rbelow(r, 36u);
    for (unsigned o = 0; o <= ops && n < 3000u; ++o) {
        if (o > 0u) {
            const unsigned pick = rbelow(r, 100u);
            if (pick < 45u) {
                b.n = 0u;
                const unsigned frames = 1u + rbelow(r, 4u);
                for (unsigned f = 0; f < frames; ++f) {
                    uint8_t frame[LLS_FRAME_MAX_WIRE];
                    buf_append(&b, frame, gen_host_frame(r, frame, &seq, step_hint));
                }
                if (rbelow(r, 8u) == 0u) {
                    mutate(r, &b, 1u + rbelow(r, K_COUNT - 2u));
                }
            } else if (pick < 80u) {
                const unsigned periods = 1u + rbelow(r, 64u);
                out[n++] = (uint8_t)(0x80u + periods - 1u);
                out[n++] = rbelow(r, 10u) == 0u ? 0xFFu : rbyte(r);
                out[n++] = (uint8_t)(int8_t)(rbelow(r, 41u) - 20u);
                out[n++] = rbelow(r, 10u) == 0u ? 0x80u : rbyte(r);
                step_hint += periods / 40u;
                if (rbelow(r, 10u) < 7u) {   /* the host reads what the board sent */
                    out[n++] = (uint8_t)(0xC8u + rbelow(r, 8u));
                }
                continue;
            } else if (pick < 95u) {
                out[n++] = (uint8_t)(0xC0u + rbelow(r, 32u));
                continue;
            } else if (pick < 99u) {
                out[n++] = (uint8_t)(0xE0u + rbelow(r, 31u));
                continue;
            } else {
                out[n++] = 0xFFu;
                step_hint = 0u;
                continue;
            }
        }
        /* the bytes of b, in receive operations of 1 .. 128 bytes */
        size_t at = 0u;
        while (at < b.n) {
            size_t piece = rbelow(r, 3u) == 0u ? 1u + rbelow(r, 16u) : 1u + rbelow(r, 128u);
            if (piece > b.n - at) {
                piece = b.n - at;
            }
            out[n++] = (uint8_t)(piece - 1u);
            memcpy(out + n, b.b + at, piece);
            n += piece;
            at += piece;
        }
    }
    return n;
}
#endif

/* ======================================================================= corpus */
static int is_directory(const char *path)
{
    struct stat s;
    return stat(path, &s) == 0 && S_ISDIR(s.st_mode);
}

static int read_file(const char *path, uint8_t **data, size_t *length)
{
    FILE *f = fopen(path, "rb");
    if (f == NULL) {
        return 0;
    }
    size_t cap = 4096u, n = 0u;
    uint8_t *p = malloc(cap);
    for (;;) {
        if (n == cap) {
            cap *= 2u;
            p = realloc(p, cap);
        }
        const size_t got = fread(p + n, 1, cap - n, f);
        n += got;
        if (got == 0u) {
            break;
        }
    }
    fclose(f);
    *data = heap_copy(p, n);   /* exactly its size */
    *length = n;
    free(p);
    return 1;
}

static int compare_names(const void *a, const void *b)
{
    return strcmp(*(const char *const *)a, *(const char *const *)b);
}

static unsigned long g_corpus_files, g_corpus_by_target[T_COUNT];

static void replay_file(const char *path)
{
    uint8_t *data = NULL;
    size_t length = 0u;
    if (!read_file(path, &data, &length)) {
        fail("cannot read %s: %s", path, strerror(errno));
        return;
    }
    ++g_corpus_files;
    if (length > 0u) {
        ++g_corpus_by_target[data[0] % T_COUNT];
    }
    const unsigned long before = g_failures;
    run_input(data, length);
    if (g_failures != before) {
        fprintf(g_log, "  (corpus file %s)\n", path);
    }
    free(data);
}

static void replay_path(const char *path)
{
    if (!is_directory(path)) {
        replay_file(path);
        return;
    }
    DIR *dir = opendir(path);
    if (dir == NULL) {
        fail("cannot open %s: %s", path, strerror(errno));
        return;
    }
    size_t count = 0u, cap = 256u;
    char **names = malloc(cap * sizeof *names);
    for (struct dirent *e; (e = readdir(dir)) != NULL;) {
        if (e->d_name[0] == '.') {
            continue;
        }
        if (count == cap) {
            cap *= 2u;
            names = realloc(names, cap * sizeof *names);
        }
        const size_t size = strlen(path) + strlen(e->d_name) + 2u;
        names[count] = malloc(size);
        snprintf(names[count], size, "%s/%s", path, e->d_name);
        ++count;
    }
    closedir(dir);
    qsort(names, count, sizeof *names, compare_names);
    for (size_t i = 0; i < count; ++i) {
        if (!is_directory(names[i])) {
            replay_file(names[i]);
        }
        free(names[i]);
    }
    free(names);
}

static unsigned long g_written;

static void write_case(const char *dir, const char *name, const uint8_t *data, size_t length)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/%s.bin", dir, name);
    FILE *f = fopen(path, "wb");
    if (f == NULL || fwrite(data, 1, length, f) != length) {
        fprintf(stderr, "fuzz_firmware: cannot write %s\n", path);
        exit(2);
    }
    fclose(f);
    ++g_written;
    run_input(data, length);   /* each file is checked as it is written */
}

/* A decoder case of the stream s (decoder version 4, flags 0). */
static size_t decoder_case(uint8_t *out, const uint8_t *s, size_t n, uint8_t version)
{
    out[0] = T_DECODER;
    out[1] = version;
    out[2] = 0x5Cu;
    memcpy(out + 3, s, n);
    return 3u + n;
}

static size_t frame_of_type(unsigned index, uint16_t seq, uint8_t version, uint8_t *out)
{
    rng_t r;
    rng_seed(&r, 1000u + index);
    lls_message m;
    gen_message(&r, &m);
    m.type = DOC_TYPES[index].type;
    return lls_frame_encode_version(&m, seq, version, out, LLS_FRAME_MAX_WIRE);
}

static size_t plan_case(uint8_t *out, unsigned kind, uint8_t side, int64_t step, int64_t current, const double *v)
{
    const unsigned n = kind == 0u ? NUM_STANCE_FIELDS : NUM_SWING_FIELDS;
    out[0] = T_PLANS;
    out[1] = (uint8_t)kind;
    out[2] = side;
    put_le(out + 3, uint64_of(step), 8u);
    put_le(out + 11, uint64_of(current), 8u);
    for (unsigned i = 0; i < n; ++i) {
        put_le(out + 19 + 8u * i, bits_of(v[i]), 8u);
    }
    return 19u + 8u * n;
}

/* Plans one step past each documented bound: a valid plan with one field at the first
 * value outside its interval (an open bound itself, or the double past a closed one). */
static void write_plan_edges(const char *dir, uint8_t *data)
{
    static const char *const stance_names[NUM_STANCE_FIELDS] = {
        "omega", "phase", "kp", "kd", "reset", "yawkp", "yawkd", "yawtd", "yawrate", "stancetime", "course"};
    static const char *const swing_names[NUM_SWING_FIELDS] = {"hip", "kp", "kd", "ff", "recirc"};
    const double stance[NUM_STANCE_FIELDS] = {20.0, 0.0, 6.0, 0.12, 0.95, 0.0, 0.0, 0.0, 0.0, 0.16, 0.0};
    const double swing[NUM_SWING_FIELDS] = {0.3, 1.6, 0.03, 1e-4, 0.7};
    char name[128];
    double v[NUM_STANCE_FIELDS];
    for (unsigned kind = 0; kind < 2u; ++kind) {
        const unsigned n = kind == 0u ? NUM_STANCE_FIELDS : NUM_SWING_FIELDS;
        for (unsigned side = 0; side < (kind == 0u ? 1u : 2u); ++side) {
            for (unsigned f = 0; f < n; ++f) {
                gspec g = kind == 0u ? STANCE_GEN[f] : SWING_GEN[f];
                if (g.unbounded) {
                    continue;
                }
                if (kind == 1u && f == W_HIP && side == 1u) {
                    g.lo = -DOC_HALF_PI;
                    g.hi = 0.0;
                }
                if (kind == 1u && f != W_HIP && side == 1u) {
                    continue;   /* the other fields once */
                }
                for (unsigned end = 0; end < 2u; ++end) {
                    memcpy(v, kind == 0u ? stance : swing, n * sizeof v[0]);
                    if (kind == 1u && side == 1u) {
                        v[W_HIP] = -v[W_HIP];
                    }
                    const double bound = end == 0u ? g.lo : g.hi;
                    const int closed = end == 0u ? g.lo_closed : g.hi_closed;
                    v[f] = closed ? nextafter(bound, end == 0u ? -INFINITY : INFINITY) : bound;
                    snprintf(name, sizeof name, "plan-edge-%s-%s%s-%s", kind == 0u ? "stance" : "swing",
                             kind == 0u ? "" : (side == 0u ? "left-" : "right-"),
                             kind == 0u ? stance_names[f] : swing_names[f], end == 0u ? "lo" : "hi");
                    write_case(dir, name, data, plan_case(data, kind, (uint8_t)side, 5, 3, v));
                }
            }
        }
    }
    /* the step index at the wire's end and past it; -0.0 where 0 is in and where it is out */
    memcpy(v, swing, sizeof swing);
    write_case(dir, "plan-edge-step-max", data, plan_case(data, 1u, 0u, 4294967295LL, 4294967295LL, v));
    write_case(dir, "plan-edge-step-2pow32", data, plan_case(data, 1u, 0u, 4294967296LL, 0, v));
    write_case(dir, "plan-edge-step-minus1", data, plan_case(data, 1u, 0u, -1, INT64_MIN, v));
    v[W_HIP] = -0.0;
    write_case(dir, "plan-edge-swing-right-hip-minus0", data, plan_case(data, 1u, 1u, 5, 3, v));
    memcpy(v, stance, sizeof stance);
    v[S_KD] = -0.0;
    v[S_YAW_KP] = -0.0;
    write_case(dir, "plan-edge-stance-kd-minus0", data, plan_case(data, 0u, 0u, 5, 3, v));
}

#if defined(LLS_FUZZ_BOARD)
/* Receive operations of at most 128 bytes each carrying bytes[0 .. size). */
static size_t put_receive(uint8_t *out, size_t n, const uint8_t *bytes, size_t size)
{
    for (size_t at = 0u; at < size;) {
        const size_t piece = size - at < 128u ? size - at : 128u;
        out[n++] = (uint8_t)(piece - 1u);
        memcpy(out + n, bytes + at, piece);
        n += piece;
        at += piece;
    }
    return n;
}

/* A board session: CONFIG (its servo part changed by `change`), the four step-0 plans,
 * ARM, then a gait (the feet alternating every 40 ms) with a HEARTBEAT every 32 ms. */
static size_t board_session(uint8_t *out, void (*change)(lls_servo_config *), double reset_fraction)
{
    size_t n = 0u;
    uint16_t seq = 1u;
    uint8_t frame[LLS_FRAME_MAX_WIRE];
    lls_message m;
    out[n++] = T_BOARD;
    out[n++] = 0u;
    memset(&m, 0, sizeof m);
    m.type = LLS_MSG_CONFIG;
    m.config.watchdog_ms = 200u;
    m.config.state_decimation = 5u;
    for (unsigned i = 0; i < LLS_NUM_MOTORS; ++i) {
        m.config.motors[i] = (lls_motor_config){4096u, 20.0f, 8.0f, 0.5f};
    }
    m.config.servo = (lls_servo_config){0.14, 0.015, 0.16, {0.04, LLS_RESET_RAMP_HOLD, 0u, 0.5}, {0.04, 0u, 0.5}, 2u};
    if (change != NULL) {
        change(&m.config.servo);
    }
    lls_message plans[5];
    memset(plans, 0, sizeof plans);
    plans[0] = m;
    for (unsigned side = 0; side < 2u; ++side) {
        lls_message *st = &plans[1u + side], *sw = &plans[3u + side];
        st->type = LLS_MSG_STANCE_PLAN;
        st->stance_plan =
            (lls_stance_plan){(uint8_t)side, 0, 20.0, 0.0, 6.0, 0.12, reset_fraction, 0.0, 0.0, 0.0, 0.0, 0.16, 0.0};
        sw->type = LLS_MSG_SWING_PLAN;
        sw->swing_plan = (lls_swing_plan){(uint8_t)side, 0, side == 0u ? 0.3 : -0.3, 1.6, 0.03, 1e-4, 0.7};
    }
    for (unsigned k = 0; k < 6u; ++k) {
        lls_message arm;
        memset(&arm, 0, sizeof arm);
        arm.type = LLS_MSG_ARM;
        arm.arm.action = LLS_ARM_ARM;
        n = put_receive(out, n, frame, lls_frame_encode(k < 5u ? &plans[k] : &arm, seq++, frame, sizeof frame));
    }
    for (unsigned k = 0; k < 8u; ++k) {
        out[n++] = 0x80u + 31u;                /* 32 periods */
        out[n++] = (uint8_t)((9u << 2) | 3u);  /* the feet alternate every 40 ms */
        out[n++] = 10u;
        out[n++] = 0u;
        out[n++] = 0xCFu;                      /* the host reads it all */
        memset(&m, 0, sizeof m);
        m.type = LLS_MSG_HEARTBEAT;
        n = put_receive(out, n, frame, lls_frame_encode(&m, seq++, frame, sizeof frame));
    }
    return n;
}

/* One SWING_PLAN for leg byte 7, then the host reads the PLAN_ACK. */
static size_t board_bad_leg(uint8_t *out)
{
    size_t n = 0u;
    uint8_t frame[LLS_FRAME_MAX_WIRE];
    lls_message m;
    out[n++] = T_BOARD;
    out[n++] = 0u;
    memset(&m, 0, sizeof m);
    m.type = LLS_MSG_SWING_PLAN;
    m.swing_plan = (lls_swing_plan){7u, 3, 0.3, 1.6, 0.03, 1e-4, 0.7};
    n = put_receive(out, n, frame, lls_frame_encode(&m, 9u, frame, sizeof frame));
    out[n++] = 0xCFu;
    return n;
}

static void inf_reset_time(lls_servo_config *c)
{
    c->crank.min_reset_time = INFINITY;
}

static void huge_step_period(lls_servo_config *c)
{
    c->step_period = DBL_MAX;
}

static void tiny_reset_time(lls_servo_config *c)
{
    /* with a plan's reset_fraction as small, a ramp of inf rad/s, evaluated at its start
     * (debounce 1: the lift-off's period is the first of the swing) */
    c->crank.min_reset_time = DBL_TRUE_MIN;
    c->debounce_samples = 1u;
}
#endif

/* The corpus: hand-made edge cases, then generated cases of every kind and verdict. */
static void write_corpus(const char *dir, uint64_t seed)
{
    static uint8_t data[STREAM_CAP];
    uint8_t s[2048] = {0};
    uint8_t frame[LLS_FRAME_MAX_WIRE];
    char name[128];
    size_t n;

    /* ---- decoder: edges ---- */
    write_case(dir, "dec-edge-empty", data, decoder_case(data, s, 0u, 4u));
    memset(s, 0, 64);
    write_case(dir, "dec-edge-zeros", data, decoder_case(data, s, 64u, 4u));
    for (unsigned i = 0; i < DOC_NUM_TYPES; ++i) {
        n = frame_of_type(i, (uint16_t)(0x0100u * i + 7u), 4u, frame);
        snprintf(name, sizeof name, "dec-edge-type-%s", DOC_TYPES[i].name);
        write_case(dir, name, data, decoder_case(data, frame, n, 4u));
    }
    n = frame_of_type(0u, 1u, 3u, frame);
    write_case(dir, "dec-edge-version3", data, decoder_case(data, frame, n, 4u));
    n = frame_of_type(1u, 1u, 4u, frame);
    write_case(dir, "dec-edge-decoder-version5", data, decoder_case(data, frame, n, 5u));
    /* runs of 159, 160, 161 non-zero bytes, each then a delimiter and a good frame */
    for (unsigned len = DOC_MAX_ENCODED - 1u; len <= DOC_MAX_ENCODED + 1u; ++len) {
        memset(s, 0x11, len);
        s[len] = 0u;
        const size_t k = frame_of_type(1u, 2u, 4u, frame);
        memcpy(s + len + 1u, frame, k);
        snprintf(name, sizeof name, "dec-edge-run%u", len);
        write_case(dir, name, data, decoder_case(data, s, len + 1u + k, 4u));
    }
    {
        /* the longest encodable body (155 bytes: 160 encoded) with a good CRC, and one byte more (161) */
        uint8_t body[DOC_MAX_BODY + 1u], raw[DOC_MAX_BODY + 5u];
        for (unsigned i = 0; i < sizeof body; ++i) {
            body[i] = (uint8_t)(i * 37u + 1u);
        }
        body[0] = 4u;
        body[1] = LLS_MSG_CONFIG;
        for (unsigned len = DOC_MAX_BODY; len <= DOC_MAX_BODY + 1u; ++len) {
            memcpy(raw, body, len);
            put_le(raw + len, ref_crc32(body, len), 4u);
            s[0] = 0u;
            const size_t k = ref_cobs_encode(raw, len + 4u, s + 1);
            s[1u + k] = 0u;
            snprintf(name, sizeof name, "dec-edge-body%u", len);
            write_case(dir, name, data, decoder_case(data, s, k + 2u, 4u));
        }
        /* a body of 0 .. 3 bytes with its CRC: short */
        for (unsigned len = 0; len < 4u; ++len) {
            const size_t k = lls_frame_encode_body(body, len, s, sizeof s);
            snprintf(name, sizeof name, "dec-edge-short%u", len);
            write_case(dir, name, data, decoder_case(data, s, k, 4u));
        }
    }
    {
        const uint8_t lone[] = {0x00, 0x01, 0x00, 0x01, 0x01, 0x01, 0x01, 0x01, 0x01, 0x01, 0x01, 0x01, 0x00};
        write_case(dir, "dec-edge-lone-codes", data, decoder_case(data, lone, sizeof lone, 4u));
        const uint8_t truncated[] = {0x00, 0x05, 0x11, 0x00, 0xFF, 0x22, 0x00, 0x02, 0x00};
        write_case(dir, "dec-edge-cobs-truncated", data, decoder_case(data, truncated, sizeof truncated, 4u));
        memset(s, 0xFF, 600);
        write_case(dir, "dec-edge-ff-run", data, decoder_case(data, s, 600u, 4u));
        /* an over-long run right after a valid frame, then a delimiter */
        const size_t k = frame_of_type(2u, 3u, 4u, frame);
        memcpy(s, frame, k);
        memset(s + k, 0x33, 200);
        s[k + 200u] = 0u;
        write_case(dir, "dec-edge-valid-then-oversize", data, decoder_case(data, s, k + 201u, 4u));
    }
    write_plan_edges(dir, data);
    /* ---- decoder: generated, five of each kind ---- */
    rng_t r;
    rng_seed(&r, seed);
    unsigned per_kind[K_COUNT] = {0};
    for (unsigned long tries = 0; tries < 100000u; ++tries) {
        unsigned kind;
        n = gen_decoder_input(&r, data, &kind);
        if (per_kind[kind] >= 5u || n > 1200u) {
            continue;
        }
        snprintf(name, sizeof name, "dec-%s-%u", KIND_NAMES[kind], per_kind[kind]++);
        write_case(dir, name, data, n);
    }
    /* ---- plans: every verdict, both kinds ---- */
    unsigned per_verdict[2][R_COUNT] = {{0}};
    for (unsigned long tries = 0; tries < 200000u; ++tries) {
        n = gen_plan_input(&r, data);
        const unsigned kind = data[1] & 1u;
        double v[NUM_STANCE_FIELDS];
        for (unsigned i = 0; i < (kind == 0u ? NUM_STANCE_FIELDS : NUM_SWING_FIELDS); ++i) {
            v[i] = double_of(get_le(data, n, 19u + 8u * i, 8u));
        }
        const unsigned verdict = rules_verdict(kind, data[2], int64_of(get_le(data, n, 3u, 8u)), v,
                                               int64_of(get_le(data, n, 11u, 8u)));
        if (per_verdict[kind][verdict] >= (verdict == R_LOADED ? 3u : 2u)) {
            continue;
        }
        snprintf(name, sizeof name, "plan-%s-%s-%u", kind == 0u ? "stance" : "swing", RESULT_NAMES[verdict],
                 per_verdict[kind][verdict]++);
        write_case(dir, name, data, n);
    }
#if defined(LLS_FUZZ_BOARD)
    /* ---- board sessions ---- */
    write_case(dir, "board-edge-gait", data, board_session(data, NULL, 0.95));
    write_case(dir, "board-edge-plan-bad-leg", data, board_bad_leg(data));
    write_case(dir, "board-edge-config-inf-min-reset-time", data, board_session(data, inf_reset_time, 0.95));
    write_case(dir, "board-edge-config-huge-step-period", data, board_session(data, huge_step_period, 0.95));
    write_case(dir, "board-edge-config-denormal-min-reset-time", data,
               board_session(data, tiny_reset_time, DBL_TRUE_MIN));
    for (unsigned k = 0, tries = 0; k < 11u && tries < 1000u; ++tries) {
        n = gen_board_input(&r, data);
        if (n > 2500u) {
            continue;
        }
        snprintf(name, sizeof name, "board-session-%u", k++);
        write_case(dir, name, data, n);
    }
#endif
    /* ---- encoder ---- */
    unsigned per_mode[4] = {0};
    for (unsigned long tries = 0; tries < 10000u; ++tries) {
        n = gen_encoder_input(&r, data);
        const unsigned mode = data[2] & 3u;
        if (per_mode[mode] >= 4u || n > 1200u) {
            continue;
        }
        const char *modes[] = {"body", "message", "cobs-encode", "cobs-decode"};
        snprintf(name, sizeof name, "enc-%s-%u", modes[mode], per_mode[mode]++);
        write_case(dir, name, data, n);
    }
}

/* ======================================================================= main */
static unsigned long parse_count(const char *s)
{
    char *end = NULL;
    const double x = strtod(s, &end);   /* 1e6 and 1000000 both */
    if (end == s || *end != '\0' || !(x >= 0.0) || x > 1e12) {
        fprintf(stderr, "fuzz_firmware: not a case count: %s\n", s);
        exit(2);
    }
    return (unsigned long)x;
}

static void usage(void)
{
    fprintf(stderr,
            "usage: fuzz_firmware [--seed N] [--decoder N] [--plans N] [--encoder N] [--board N]\n"
            "                     [--corpus DIR]... [FILE...] [--write-corpus DIR] [--emit-plans FILE|-]\n"
            "                     [--artifacts DIR] [--strict]\n");
}

int main(int argc, char **argv)
{
    uint64_t seed = 1u;
    unsigned long counts[T_COUNT] = {0};
    int counts_given = 0;
    const char *corpus[64];
    size_t num_corpus = 0u;
    const char *write_dir = NULL, *emit_path = NULL;
    g_log = stdout;
    for (int i = 1; i < argc; ++i) {
        const char *a = argv[i];
        const int has_value = i + 1 < argc;
        if (!strcmp(a, "--seed") && has_value) {
            seed = strtoull(argv[++i], NULL, 0);
        } else if (!strcmp(a, "--decoder") && has_value) {
            counts[T_DECODER] = parse_count(argv[++i]);
            counts_given = 1;
        } else if (!strcmp(a, "--plans") && has_value) {
            counts[T_PLANS] = parse_count(argv[++i]);
            counts_given = 1;
        } else if (!strcmp(a, "--encoder") && has_value) {
            counts[T_ENCODER] = parse_count(argv[++i]);
            counts_given = 1;
        } else if (!strcmp(a, "--board") && has_value) {
            counts[T_BOARD] = parse_count(argv[++i]);
            counts_given = 1;
        } else if (!strcmp(a, "--corpus") && has_value) {
            if (num_corpus < 64u) {
                corpus[num_corpus++] = argv[++i];
            }
        } else if (!strcmp(a, "--write-corpus") && has_value) {
            write_dir = argv[++i];
        } else if (!strcmp(a, "--emit-plans") && has_value) {
            emit_path = argv[++i];
        } else if (!strcmp(a, "--artifacts") && has_value) {
            g_artifacts = argv[++i];
        } else if (!strcmp(a, "--strict")) {
            g_strict = 1;
        } else if (!strcmp(a, "-h") || !strcmp(a, "--help")) {
            usage();
            return 0;
        } else if (a[0] == '-') {
            usage();
            return 2;
        } else if (num_corpus < 64u) {
            corpus[num_corpus++] = a;
        }
    }
    if (emit_path != NULL) {
        if (!strcmp(emit_path, "-")) {
            g_emit = stdout;
            g_log = stderr;
        } else {
            g_emit = fopen(emit_path, "wb");
            if (g_emit == NULL) {
                fprintf(stderr, "fuzz_firmware: cannot write %s\n", emit_path);
                return 2;
            }
        }
    }
    if (!counts_given && num_corpus == 0u && write_dir == NULL) {
        counts[T_DECODER] = counts[T_PLANS] = counts[T_ENCODER] = counts[T_BOARD] = 10000u;
    }
#if !defined(LLS_FUZZ_BOARD)
    counts[T_BOARD] = 0u;
#endif
#if defined(LLS_FUZZ_HAVE_DEATH_CALLBACK)
    __sanitizer_set_death_callback(on_death);
#endif
    signal(SIGABRT, on_abort);
    fprintf(g_log, "fuzz_firmware: seed %" PRIu64 ", sanitizers %s\n", seed,
#if defined(__SANITIZE_ADDRESS__)
            "address,undefined"
#else
            "none"
#endif
    );
    check_header_bounds();

    if (write_dir != NULL) {
        write_corpus(write_dir, seed);
        fprintf(g_log, "corpus written: %lu files in %s\n", g_written, write_dir);
    }
    if (num_corpus > 0u) {
        const double t0 = seconds_now();
        for (size_t i = 0; i < num_corpus; ++i) {
            replay_path(corpus[i]);
        }
        fprintf(g_log, "corpus: %lu files (decoder %lu, plans %lu, encoder %lu, board %lu) in %.2f s\n",
                g_corpus_files, g_corpus_by_target[T_DECODER], g_corpus_by_target[T_PLANS],
                g_corpus_by_target[T_ENCODER], g_corpus_by_target[T_BOARD], seconds_now() - t0);
    }

    static uint8_t data[STREAM_CAP];
    rng_t r;
    for (unsigned t = 0; t < T_COUNT; ++t) {
        rng_seed(&r, seed * 0x100000001B3ull + t);
        const double t0 = seconds_now();
        for (unsigned long c = 0; c < counts[t]; ++c) {
            size_t n;
            unsigned kind;
            if (t == T_DECODER) {
                n = gen_decoder_input(&r, data, &kind);
            } else if (t == T_PLANS) {
                n = gen_plan_input(&r, data);
            } else if (t == T_ENCODER) {
                n = gen_encoder_input(&r, data);
            } else {
#if defined(LLS_FUZZ_BOARD)
                n = gen_board_input(&r, data);
#else
                break;
#endif
            }
            /* each case in an exact-size block: reading past the input is a report */
            uint8_t *input = heap_copy(data, n);
            run_input(input, n);
            free(input);
            if (g_failures > 100u) {
                break;
            }
        }
        const double dt = seconds_now() - t0;
        if (t == T_DECODER) {
            g_dec.seconds = dt;
        } else if (t == T_PLANS) {
            g_plan.seconds = dt;
        } else if (t == T_ENCODER) {
            g_enc.seconds = dt;
        } else {
            g_board.seconds = dt;
        }
    }

    if (g_dec.cases > 0u) {
        fprintf(g_log,
                "decoder: %lu cases, %lu bytes, %lu chunks: %lu valid, bad cobs %lu short %lu crc %lu version %lu "
                "type %lu length %lu oversize %lu; %lu feed calls; %lu decoded plans checked; %.2f s\n",
                g_dec.cases, g_dec.bytes, g_dec.chunks, g_dec.valid, g_dec.bad[0], g_dec.bad[1], g_dec.bad[2],
                g_dec.bad[3], g_dec.bad[4], g_dec.bad[5], g_dec.bad[6], g_dec.feed_calls, g_dec.wire_plans,
                g_dec.seconds);
    }
    if (g_plan.cases > 0u) {
        fprintf(g_log, "plans: %lu cases (stance %lu, swing %lu, %lu through the wire):", g_plan.cases,
                g_plan.stance, g_plan.swing, g_plan.wire);
        for (unsigned i = 0; i < R_COUNT; ++i) {
            if (i != R_REPEATED) {
                fprintf(g_log, " %s %lu", RESULT_NAMES[i], g_plan.result[i]);
            }
        }
        fprintf(g_log, "; %.2f s\n", g_plan.seconds);
    }
    if (g_enc.cases > 0u) {
        fprintf(g_log,
                "encoder: %lu cases, %lu frames encoded, %lu refused (no room or too long), cobs %lu encoded "
                "%lu decoded %lu invalid refused; %.2f s\n",
                g_enc.cases, g_enc.encoded, g_enc.refused, g_enc.cobs_encoded, g_enc.cobs_decoded, g_enc.cobs_invalid,
                g_enc.seconds);
    }
#if defined(LLS_FUZZ_BOARD)
    if (g_board.cases > 0u) {
        fprintf(g_log,
                "board: %lu cases, %lu operations, %lu bytes received, %lu frames (%lu plans), %lu control periods "
                "(%lu armed, %lu with the servo), %lu reboots; sent %lu frames (%lu dropped), %lu PLAN_ACKs (%lu "
                "LOADED), %lu held-plan checks, %lu NaN currents; %.2f s\n",
                g_board.cases, g_board.ops, g_board.rx_bytes, g_board.rx_frames, g_board.plan_frames, g_board.periods,
                g_board.armed_periods, g_board.servo_periods, g_board.reboots, g_board.tx_frames, g_board.tx_dropped,
                g_board.acks, g_board.acks_loaded, g_board.held_checks, g_board.nan_currents, g_board.seconds);
    }
#else
    fprintf(g_log, "board: not built (no lls_fw/board.h)%s\n", g_board.skipped ? ", its corpus cases skipped" : "");
#endif
    if (g_contract > 0u) {
        fprintf(g_log, "known deviations: %lu (failures with --strict):", g_contract);
        for (unsigned k = 0; k < KNOWN_COUNT; ++k) {
            if (g_known[k] > 0u) {
                fprintf(g_log, " %s %lu;", KNOWN_NAMES[k], g_known[k]);
            }
        }
        fprintf(g_log, "\n");
    }
    fprintf(g_log, "failures: %lu\n", g_failures);
    if (g_emit != NULL && g_emit != stdout) {
        fclose(g_emit);
    }
    fflush(NULL);
    return g_failures > 0u ? 1 : 0;
}
#endif
