/* The emulator's block hook in C (see ../tm4c/native.py): Unicorn calls it before every basic
 * block; it adds the block's instruction count (one cycle each) to the cycle clock, runs
 * cortex_m::asm::delay's `subs rN, #1; bne .-2` loop in one step, notes a `b .` hang, and stops
 * the emulation at the next scheduled stop. The Python register models read and jump the same
 * clock through the shared struct. Counting per block in C instead of in a Python callback is
 * what makes the emulator run faster than the board. */
#include <stdint.h>
#include <string.h>

typedef void uc_engine;
typedef int (*mem_read_fn)(uc_engine *, uint64_t, void *, size_t);
typedef int (*reg_read_fn)(uc_engine *, int, void *);
typedef int (*reg_write_fn)(uc_engine *, int, const void *);
typedef int (*emu_stop_fn)(uc_engine *);

#define CODE_HALFWORDS (0x40000 / 2) /* 256 KiB flash */
#define UC_ARM_REG_R0 66

struct clock {
    uint64_t cycles;     /* CPU cycles since reset */
    uint64_t ticks;      /* 2.5 ns ticks since reset */
    uint64_t tpc;        /* ticks per cycle */
    uint64_t stop_ticks; /* stop the emulation at or after this */
    uint64_t blocks;     /* blocks executed */
    uint64_t cur_block;  /* address of the block executing */
    uint64_t hang_at;    /* address of a `b .` reached, 0 if none */
    mem_read_fn mem_read;
    reg_read_fn reg_read;
    reg_write_fn reg_write;
    emu_stop_fn emu_stop;
    /* per halfword of flash: 0 unknown, else 1 + instruction count (low 6 bits) with flags */
    uint16_t info[CODE_HALFWORDS];
    uint16_t size[CODE_HALFWORDS];
};

#define F_HANG 0x0100
#define F_DELAY 0x0200 /* delay register number in bits 12..14 */

static uint16_t decode(struct clock *c, uc_engine *uc, uint64_t address, uint32_t size) {
    uint8_t code[512];
    uint32_t n = size < sizeof code ? size : sizeof code;
    uint16_t info = 0;
    uint32_t count = 0, i = 0;
    if (c->mem_read(uc, address, code, n) != 0) return 1 + 1;
    while (i + 1 < n) {
        uint16_t hw = code[i] | (code[i + 1] << 8);
        if (hw == 0xE7FE && n == 2) info |= F_HANG;
        /* a 32-bit Thumb instruction starts with 0b11101, 0b11110 or 0b11111 (ARMv7-M A5.1) */
        i += ((hw >> 11) >= 0x1D) ? 4 : 2;
        count++;
    }
    if (count == 0) count = 1;
    if (count > 250) count = 250;
    if (n == 4) {
        uint16_t hw0 = code[0] | (code[1] << 8), hw1 = code[2] | (code[3] << 8);
        if ((hw0 & 0xF8FF) == 0x3801 && hw1 == 0xD1FD) info |= F_DELAY | (((hw0 >> 8) & 7) << 12);
    }
    return info | (uint16_t)(count & 0xFF);
}

void block_hook(uc_engine *uc, uint64_t address, uint32_t size, void *user) {
    struct clock *c = (struct clock *)user;
    uint16_t info;
    uint64_t idx = address >> 1;
    if (idx < CODE_HALFWORDS && c->size[idx] == size && c->info[idx]) {
        info = c->info[idx];
    } else {
        info = decode(c, uc, address, size);
        if (idx < CODE_HALFWORDS) {
            c->info[idx] = info;
            c->size[idx] = (uint16_t)size;
        }
    }
    uint64_t n = info & 0xFF;
    c->blocks++;
    c->cur_block = address;
    c->cycles += n;
    c->ticks += n * c->tpc;
    if (info & F_DELAY) {
        int reg = UC_ARM_REG_R0 + ((info >> 12) & 7);
        uint32_t v = 0;
        c->reg_read(uc, reg, &v);
        if (v > 1) {
            uint32_t one = 1;
            c->reg_write(uc, reg, &one);
            c->cycles += 2 * (uint64_t)(v - 1);
            c->ticks += 2 * (uint64_t)(v - 1) * c->tpc;
        }
    }
    if (info & F_HANG) {
        c->hang_at = address;
        c->emu_stop(uc);
        return;
    }
    if (c->ticks >= c->stop_ticks) c->emu_stop(uc);
}
