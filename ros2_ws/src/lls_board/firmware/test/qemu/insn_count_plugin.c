/* A QEMU TCG plugin that counts the guest instructions between marker calls.
 *
 * QEMU's mps2-an500 does not model the Cortex-M7's DWT cycle counter (DWT_CTRL
 * and DWT_CYCCNT read as zero), and Debian's qemu-system-arm 7.2 ships no
 * contrib plugins, but it is built with plugin support: this plugin is loaded with
 *   qemu-system-arm ... -plugin /path/libinsn_count_plugin.so,out=FILE
 * It adds one to a counter before every guest instruction (an inline op, exact
 * to the instruction), and at the first instruction of a function named
 *   lls_insn_mark_begin    remembers the count;
 *   lls_insn_mark_<name>   writes "<name> <instructions since the last begin>" to FILE
 *                          (stderr without out=), one line per window, in order.
 * A marker must be a function of one instruction (an empty noinline function:
 * "bx lr"), as in test_servo_vectors.c. The count of a window includes the
 * markers' own instructions (the begin marker's body and the caller's code
 * between the two calls): a "begin; calibrate" pair measures them, to subtract.
 *
 * This counts instructions, not cycles: the Cortex-M7 is dual-issue with a
 * 6-stage pipeline, caches and FPU latencies, so cycles can be fewer or more.
 *
 * The declarations below are the plugin API of QEMU 7.x (QEMU_PLUGIN_VERSION 1,
 * include/qemu/qemu-plugin.h of that release), only the calls used here; the
 * functions are the QEMU executable's own (resolved when QEMU loads the plugin).
 * Built by scripts/build_firmware.sh with the host tests (a MODULE library).
 */
#include <inttypes.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

/* ------------------------------------------------------------------ QEMU 7.x plugin API (version 1) */
#define QEMU_PLUGIN_EXPORT __attribute__((visibility("default")))
typedef uint64_t qemu_plugin_id_t;
typedef struct {
    const char *target_name;
    struct {
        int min;
        int cur;
    } version;
    bool system_emulation;
    union {
        struct {
            int smp_vcpus;
            int max_vcpus;
        } system;
    };
} qemu_info_t;
struct qemu_plugin_tb;
struct qemu_plugin_insn;
enum qemu_plugin_cb_flags { QEMU_PLUGIN_CB_NO_REGS, QEMU_PLUGIN_CB_R_REGS, QEMU_PLUGIN_CB_RW_REGS };
enum qemu_plugin_op { QEMU_PLUGIN_INLINE_ADD_U64 };
typedef void (*qemu_plugin_udata_cb_t)(qemu_plugin_id_t id, void *userdata);
typedef void (*qemu_plugin_vcpu_udata_cb_t)(unsigned int vcpu_index, void *userdata);
typedef void (*qemu_plugin_vcpu_tb_trans_cb_t)(qemu_plugin_id_t id, struct qemu_plugin_tb *tb);
void qemu_plugin_register_vcpu_tb_trans_cb(qemu_plugin_id_t id, qemu_plugin_vcpu_tb_trans_cb_t cb);
void qemu_plugin_register_vcpu_insn_exec_cb(struct qemu_plugin_insn *insn, qemu_plugin_vcpu_udata_cb_t cb,
                                            enum qemu_plugin_cb_flags flags, void *userdata);
void qemu_plugin_register_vcpu_insn_exec_inline(struct qemu_plugin_insn *insn, enum qemu_plugin_op op, void *ptr,
                                                uint64_t imm);
void qemu_plugin_register_atexit_cb(qemu_plugin_id_t id, qemu_plugin_udata_cb_t cb, void *userdata);
size_t qemu_plugin_tb_n_insns(const struct qemu_plugin_tb *tb);
struct qemu_plugin_insn *qemu_plugin_tb_get_insn(const struct qemu_plugin_tb *tb, size_t idx);
const char *qemu_plugin_insn_symbol(const struct qemu_plugin_insn *insn);
void qemu_plugin_outs(const char *string);

QEMU_PLUGIN_EXPORT int qemu_plugin_version = 1;
QEMU_PLUGIN_EXPORT int qemu_plugin_install(qemu_plugin_id_t id, const qemu_info_t *info, int argc, char **argv);

/* ------------------------------------------------------------------ the counter */
#define MARK_PREFIX "lls_insn_mark_"
#define MAX_MARKS 16

static uint64_t executed;          /* guest instructions so far (one vCPU: no atomics needed) */
static uint64_t window_start;
static int window_open;
static FILE *out;
static char mark_names[MAX_MARKS][64];
static unsigned mark_count;
static uint64_t mark_windows[MAX_MARKS], mark_total[MAX_MARKS], mark_max[MAX_MARKS];

static void on_begin(unsigned int vcpu, void *userdata)
{
    (void)vcpu;
    (void)userdata;
    window_start = executed;
    window_open = 1;
}

static void on_mark(unsigned int vcpu, void *userdata)
{
    const unsigned id = (unsigned)(uintptr_t)userdata;
    uint64_t n;
    (void)vcpu;
    if (!window_open) {
        return;
    }
    n = executed - window_start;
    window_open = 0;
    fprintf(out, "%s %" PRIu64 "\n", mark_names[id], n);
    mark_windows[id] += 1u;
    mark_total[id] += n;
    if (n > mark_max[id]) {
        mark_max[id] = n;
    }
}

/* The id of a marker's name (its suffix after MARK_PREFIX), or -1 when the table is full. */
static int mark_id(const char *suffix)
{
    for (unsigned i = 0; i < mark_count; ++i) {
        if (strcmp(mark_names[i], suffix) == 0) {
            return (int)i;
        }
    }
    if (mark_count == MAX_MARKS) {
        return -1;
    }
    snprintf(mark_names[mark_count], sizeof mark_names[0], "%s", suffix);
    return (int)mark_count++;
}

static void on_translate(qemu_plugin_id_t id, struct qemu_plugin_tb *tb)
{
    const size_t n = qemu_plugin_tb_n_insns(tb);
    const char *previous = NULL;
    (void)id;
    for (size_t i = 0; i < n; ++i) {
        struct qemu_plugin_insn *insn = qemu_plugin_tb_get_insn(tb, i);
        const char *symbol = qemu_plugin_insn_symbol(insn);
        qemu_plugin_register_vcpu_insn_exec_inline(insn, QEMU_PLUGIN_INLINE_ADD_U64, &executed, 1u);
        /* A marker's first instruction: the first of its symbol in this block (a call starts a block). */
        if (symbol != NULL && strncmp(symbol, MARK_PREFIX, strlen(MARK_PREFIX)) == 0
            && (previous == NULL || strcmp(symbol, previous) != 0)) {
            const char *suffix = symbol + strlen(MARK_PREFIX);
            if (strcmp(suffix, "begin") == 0) {
                qemu_plugin_register_vcpu_insn_exec_cb(insn, on_begin, QEMU_PLUGIN_CB_NO_REGS, NULL);
            } else {
                const int mark = mark_id(suffix);
                if (mark >= 0) {
                    qemu_plugin_register_vcpu_insn_exec_cb(insn, on_mark, QEMU_PLUGIN_CB_NO_REGS,
                                                           (void *)(uintptr_t)mark);
                }
            }
        }
        previous = symbol;
    }
}

static void report(qemu_plugin_id_t id, void *userdata)
{
    char line[160];
    (void)id;
    (void)userdata;
    for (unsigned i = 0; i < mark_count; ++i) {
        snprintf(line, sizeof line, "insn_count: %s: %" PRIu64 " windows, mean %.1f, max %" PRIu64 " instructions\n",
                 mark_names[i], mark_windows[i],
                 mark_windows[i] ? (double)mark_total[i] / (double)mark_windows[i] : 0.0, mark_max[i]);
        qemu_plugin_outs(line);
    }
    snprintf(line, sizeof line, "insn_count: %" PRIu64 " guest instructions in all\n", executed);
    qemu_plugin_outs(line);
    if (out != stderr) {
        fclose(out);
    }
}

int qemu_plugin_install(qemu_plugin_id_t id, const qemu_info_t *info, int argc, char **argv)
{
    (void)info;
    out = stderr;
    for (int i = 0; i < argc; ++i) {
        if (strncmp(argv[i], "out=", 4) == 0) {
            out = fopen(argv[i] + 4, "w");
            if (out == NULL) {
                fprintf(stderr, "insn_count: cannot write %s\n", argv[i] + 4);
                return 1;
            }
        } else {
            fprintf(stderr, "insn_count: unknown argument '%s' (out=FILE)\n", argv[i]);
            return 1;
        }
    }
    qemu_plugin_register_vcpu_tb_trans_cb(id, on_translate);
    qemu_plugin_register_atexit_cb(id, report, NULL);
    return 0;
}
