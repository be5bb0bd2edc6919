/*
 * An exact instruction counter for QEMU 7.2's TCG (plugin API v1).
 *
 * Every guest instruction gets an inline add to one counter, so the count
 * is exact and deterministic, whatever -icount or the host does. At exit
 * it prints `insns=N` through qemu_plugin_outs (enable with `-d plugin`).
 *
 * With the argument `hist=FILE` it also counts per guest address and
 * writes `ADDRESS COUNT` lines (hex, decimal) to FILE at exit, for
 * `firmware/profile.sh` to fold into functions.
 *
 *   gcc -O2 -shared -fPIC -o icount.so icount.c
 *   qemu-system-arm ... -plugin ./icount.so[,hist=FILE] -d plugin
 *
 * Debian ships no qemu-plugin.h, so the few declarations used are written
 * out here, as QEMU 7.2's include/qemu/qemu-plugin.h declares them.
 */
#include <inttypes.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef uint64_t qemu_plugin_id_t;
typedef struct qemu_info_t qemu_info_t;
struct qemu_plugin_tb;
struct qemu_plugin_insn;
enum qemu_plugin_op { QEMU_PLUGIN_INLINE_ADD_U64 };
typedef void (*qemu_plugin_vcpu_tb_trans_cb_t)(qemu_plugin_id_t id, struct qemu_plugin_tb *tb);
typedef void (*qemu_plugin_udata_cb_t)(qemu_plugin_id_t id, void *userdata);

void qemu_plugin_register_vcpu_tb_trans_cb(qemu_plugin_id_t id, qemu_plugin_vcpu_tb_trans_cb_t cb);
size_t qemu_plugin_tb_n_insns(const struct qemu_plugin_tb *tb);
struct qemu_plugin_insn *qemu_plugin_tb_get_insn(const struct qemu_plugin_tb *tb, size_t idx);
uint64_t qemu_plugin_insn_vaddr(const struct qemu_plugin_insn *insn);
void qemu_plugin_register_vcpu_insn_exec_inline(struct qemu_plugin_insn *insn, enum qemu_plugin_op op,
                                                void *ptr, uint64_t imm);
void qemu_plugin_register_atexit_cb(qemu_plugin_id_t id, qemu_plugin_udata_cb_t cb, void *userdata);
void qemu_plugin_outs(const char *string);

__attribute__((visibility("default"))) int qemu_plugin_version = 1;

/* One guest address' counter. Slots are allocated in fixed chunks, never
 * moved, because the inline adds hold their addresses. */
struct slot {
    uint64_t vaddr;
    uint64_t count;
};
#define CHUNK 65536
struct chunk {
    struct slot slots[CHUNK];
    size_t used;
    struct chunk *next;
};

static uint64_t total;
static struct chunk *chunks;
static char *hist_path;

static struct slot *new_slot(uint64_t vaddr)
{
    if (!chunks || chunks->used == CHUNK) {
        struct chunk *c = calloc(1, sizeof *c);
        if (!c) {
            return NULL;
        }
        c->next = chunks;
        chunks = c;
    }
    struct slot *s = &chunks->slots[chunks->used++];
    s->vaddr = vaddr;
    return s;
}

static void on_translate(qemu_plugin_id_t id, struct qemu_plugin_tb *tb)
{
    (void)id;
    size_t n = qemu_plugin_tb_n_insns(tb);
    for (size_t i = 0; i < n; i++) {
        struct qemu_plugin_insn *insn = qemu_plugin_tb_get_insn(tb, i);
        qemu_plugin_register_vcpu_insn_exec_inline(insn, QEMU_PLUGIN_INLINE_ADD_U64, &total, 1);
        if (hist_path) {
            struct slot *s = new_slot(qemu_plugin_insn_vaddr(insn));
            if (s) {
                qemu_plugin_register_vcpu_insn_exec_inline(insn, QEMU_PLUGIN_INLINE_ADD_U64, &s->count, 1);
            }
        }
    }
}

static void at_exit(qemu_plugin_id_t id, void *userdata)
{
    (void)id;
    (void)userdata;
    char line[64];
    snprintf(line, sizeof line, "insns=%" PRIu64 "\n", total);
    qemu_plugin_outs(line);
    if (hist_path) {
        FILE *f = fopen(hist_path, "w");
        if (!f) {
            qemu_plugin_outs("icount: cannot write the histogram\n");
            return;
        }
        /* A re-translated block has several slots for one address; the
         * reader sums them. */
        for (struct chunk *c = chunks; c; c = c->next) {
            for (size_t i = 0; i < c->used; i++) {
                if (c->slots[i].count) {
                    fprintf(f, "%" PRIx64 " %" PRIu64 "\n", c->slots[i].vaddr, c->slots[i].count);
                }
            }
        }
        fclose(f);
    }
}

__attribute__((visibility("default"))) int qemu_plugin_install(qemu_plugin_id_t id, const qemu_info_t *info,
                                                                int argc, char **argv)
{
    (void)info;
    for (int i = 0; i < argc; i++) {
        if (strncmp(argv[i], "hist=", 5) == 0) {
            hist_path = argv[i] + 5;
        } else {
            fprintf(stderr, "icount: unknown argument %s\n", argv[i]);
            return -1;
        }
    }
    qemu_plugin_register_vcpu_tb_trans_cb(id, on_translate);
    qemu_plugin_register_atexit_cb(id, at_exit, NULL);
    return 0;
}
