/*
 * tuktuk_sim.c - run the real tuktuk UNO firmware (.elf) in simavr with two virtual MPU-6050
 * on its I2C bus and its UART0 on a pseudo-terminal, like the HC-05.
 *
 * Written against the libsimavr 1.6 API (Debian libsimavr-dev): the TWI master raises
 * messages on its TWI_IRQ_OUTPUT (START+address, WRITE, READ, STOP) and a slave answers on
 * TWI_IRQ_INPUT (ACK, READ data), synchronously. No answer = NACK.
 *
 * Virtual MPU-6050 (RM-MPU-6000A-00): registers SMPLRT_DIV 0x19, CONFIG 0x1A, ACCEL_CONFIG
 * 0x1C, INT_ENABLE 0x38, INT_STATUS 0x3A, ACCEL_XOUT_H..ACCEL_ZOUT_L 0x3B..0x40 (big-endian),
 * PWR_MGMT_1 0x6B (reset value 0x40 = sleep), WHO_AM_I 0x75 (0x68); every other register
 * reads back what was written. A read transaction whose register pointer is in 0x3A..0x40
 * latches the sensor's data registers, unless the sensor sleeps (then they read 0):
 *   - by default a fresh sample on every such read: the n-th latch of a sensor returns feed
 *     row n, and INT_STATUS.DATA_RDY reads 1 whenever DATA_RDY_EN (INT_ENABLE bit 0) is set;
 *   - with --clock ADDR:OFFSET[:PHASE_MS] the sensor samples on its own clock: at
 *     1 kHz / (1 + SMPLRT_DIV) with the DLPF on (8 kHz without, accelerometer at most 1 kHz),
 *     times (1 + OFFSET), from PHASE_MS after it was woken or its rate was set; a read returns
 *     the latest sample (kept between updates: a read before the next update repeats it) and
 *     the feed row at that sample's instant (--feed-rate, default 250 rows/s). DATA_RDY reads
 *     1 only when a new sample arrived since the last INT_STATUS read (cleared by the read).
 *     Each latch also logs "clock ADDR K SAMPLE_CYCLE" (K = the sensor's sample number).
 * --part ADDR:6500 gives the MPU-6500 register map (WHO_AM_I 0x70; accelerometer filter in
 * ACCEL_CONFIG2 0x1D, reset 0x00 = 218 Hz, RM-MPU-6500 4.7). The summary prints each sensor's
 * accelerometer bandwidth and rate from its registers at the end (accel_bw_*, accel_rate_*).
 *
 * Feed: text lines "sx sy sz dx dy dz" of raw counts (spaces or commas), from a file or a
 * pipe ("-" = stdin). At the end of the feed the last row is held. With --feed-range G the
 * rows are counts at +-G g and each sensor converts them to its own ACCEL_CONFIG range,
 * rounding and saturating at -32768/32767 like the ADC; without it they pass through as is.
 *
 * Faults (simulated seconds; T1 may be "inf"):
 *   --fault nack:ADDR:T0:T1   the sensor at ADDR does not acknowledge its address; when it
 *                             answers again it is in its power-on state (asleep, 0x40)
 *   --fault stuck:T0:T1       the bus is stuck: no TWI operation completes (TWCR writes ignored)
 *                             and SDA (PC4) reads low; the firmware's bus-clear SCL pulses on
 *                             PC5 are counted ("scl_fall" lines, summary scl_falls)
 *   --fault oflow:ADDR:T0:T1  INT_STATUS.FIFO_OFLOW_INT (bit 4) reads 1
 *   --fault glitch:ADDR:T0:T1 the sensor does not acknowledge (noise on its cable) but keeps
 *                             its state
 *   --fault sleep:ADDR:T      a power glitch at T: the sensor resets to its power-on state
 *                             (asleep, registers cleared) but keeps acknowledging
 *
 * Output: "pty /dev/pts/N" on stdout once the pty exists; the event log (--log, default
 * stderr) has one line per event: "write ADDR REG VALUE CYCLE", "latch ADDR ROW CYCLE",
 * "fault ...", "mark ..." (profile builds) and a closing "summary ...".
 *
 * Usage: tuktuk_sim [--feed FILE|-] [--seconds S] [--realtime] [--no-pty] [--uart-out FILE]
 *                   [--log FILE] [--frame-times FILE] [--fault SPEC]... [--whoami ADDR:VALUE]
 *                   [--profile-isr] FIRMWARE.elf
 * --profile-isr times the UART-UDRE, TWI and timer-0 interrupt routines ("profile isr_*").
 * --poke ADDR:SIZE:VALUE@T writes a 1/2/4-byte little-endian VALUE at data address ADDR (hex,
 * as avr-nm prints it) at simulated time T, e.g. timer0_overflow_count to bring micros()
 * near its 2^32 wrap.
 */
#include <errno.h>
#include <fcntl.h>
#include <pty.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/prctl.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

#include "avr_ioport.h"
#include "avr_twi.h"
#include "avr_uart.h"
#include "sim_avr.h"
#include "sim_elf.h"
#include "sim_io.h"
#include "sim_irq.h"

#define F_CPU_HZ 16000000u
#define TWCR_ADDR 0xBC  /* ATmega328P data-space address of TWCR */
#define GPIOR0_ADDR 0x3E
#define WDTCSR_ADDR 0x60 /* watchdog control: WDE bit 3, WDP3 bit 5, WDP2..0 bits 2..0 */
#define MAX_FAULTS 16
#define PTY_RING 4096   /* bytes held while nobody reads the pty (~0.35 s at 250 Hz) */

/* ---- the feed ------------------------------------------------------------------------------ */
typedef struct {
    FILE *f;
    int16_t (*rows)[6];
    size_t cap, count; /* rows[0..count) hold feed rows base .. base+count-1 */
    uint64_t base;
    int eof;
    int16_t last[6];
} feed_t;

static int feed_read_row(feed_t *fd, int16_t row[6])
{
    char line[256];
    while (fd->f && fgets(line, sizeof line, fd->f)) {
        long v[6];
        char *p = line;
        int k;
        for (k = 0; k < 6; k++) {
            char *end;
            while (*p == ' ' || *p == ',' || *p == '\t')
                p++;
            v[k] = strtol(p, &end, 10);
            if (end == p)
                break;
            p = end;
        }
        if (k < 6)
            continue; /* blank or comment line */
        for (k = 0; k < 6; k++)
            row[k] = (int16_t)(v[k] < -32768 ? -32768 : v[k] > 32767 ? 32767 : v[k]);
        return 1;
    }
    return 0;
}

/* Row `index` of the feed for sensor columns [col, col+3). Rows are kept until every sensor has
 * passed them (a sensor that is down lags; after 65536 rows of lag its rows are dropped). */
static void feed_get(feed_t *fd, uint64_t index, int col, int16_t out[3])
{
    while (!fd->eof && index >= fd->base + fd->count) {
        int16_t row[6];
        if (!feed_read_row(fd, row)) {
            fd->eof = 1;
            break;
        }
        if (fd->count == fd->cap) {
            fd->cap = fd->cap ? fd->cap * 2 : 1024;
            fd->rows = realloc(fd->rows, fd->cap * sizeof *fd->rows);
        }
        memcpy(fd->rows[fd->count++], row, sizeof row);
        memcpy(fd->last, row, sizeof row);
    }
    if (index >= fd->base && index < fd->base + fd->count)
        memcpy(out, &fd->rows[index - fd->base][col], 3 * sizeof(int16_t));
    else
        memcpy(out, &fd->last[col], 3 * sizeof(int16_t));
}

static void feed_trim(feed_t *fd, uint64_t keep_from)
{
    if (fd->count - 0 > 65536 && keep_from < fd->base + fd->count - 65536)
        keep_from = fd->base + fd->count - 65536;
    if (keep_from > fd->base && keep_from - fd->base > 4096) {
        size_t drop = (size_t)(keep_from - fd->base);
        if (drop > fd->count)
            drop = fd->count;
        memmove(fd->rows, fd->rows + drop, (fd->count - drop) * sizeof *fd->rows);
        fd->count -= drop;
        fd->base += drop;
    }
}

/* ---- faults -------------------------------------------------------------------------------- */
typedef enum { FAULT_NACK, FAULT_STUCK, FAULT_OFLOW, FAULT_SLEEP, FAULT_GLITCH } fault_kind;
typedef struct {
    fault_kind kind;
    uint8_t addr;
    double t0, t1;
    int done; /* FAULT_SLEEP: applied */
} fault_t;

static fault_t faults[MAX_FAULTS];
static int n_faults;

static avr_t *avr;
static FILE *logf;

static double sim_seconds(void) { return (double)avr->cycle / F_CPU_HZ; }

static int fault_active(fault_kind kind, uint8_t addr)
{
    double t = sim_seconds();
    for (int i = 0; i < n_faults; i++)
        if (faults[i].kind == kind && (kind == FAULT_STUCK || faults[i].addr == addr) &&
            t >= faults[i].t0 && t < faults[i].t1)
            return 1;
    return 0;
}

/* ---- virtual MPU-6050 ----------------------------------------------------------------------- */
typedef struct {
    avr_irq_t *irq; /* [0] = our output to the TWI input, [1] = TWI output to us */
    uint8_t addr;   /* 7-bit */
    int col;        /* feed columns */
    uint8_t regs[128];
    uint8_t ptr;    /* register pointer */
    int selected, reading, index;
    int16_t sample[3];
    uint64_t latches; /* rows used so far */
    uint64_t row_next; /* the lowest feed row this sensor may still need */
    uint64_t writes, nacks;
    int nacking;     /* for logging fault edges */
    int power_lost;  /* a nack or stuck fault (not a glitch) during the current nacking */
    int part6500;    /* MPU-6500 register map */
    int clocked;     /* own sample clock (--clock) */
    double offset, phase_s;
    uint64_t clock_ref; /* cycle the sample clock (re)started: wake or a rate change */
    int64_t k_shown;    /* sample number in the data registers (-1: none yet) */
    int data_rdy;       /* a new sample since the last INT_STATUS read */
    uint64_t repeats;   /* latches that returned the same sample as the one before */
} mpu_t;

static mpu_t mpus[2];
static feed_t feed;
static double feed_rate = 250.0;
static int feed_range; /* 0: pass the feed through */

static void mpu_reset(mpu_t *m, uint8_t whoami)
{
    memset(m->regs, 0, sizeof m->regs);
    m->regs[0x6B] = 0x40; /* PWR_MGMT_1 reset value: SLEEP */
    m->regs[0x75] = whoami;
    m->k_shown = -1;
    m->data_rdy = 0;
    m->clock_ref = avr ? avr->cycle : 0;
}

/* Accelerometer output rate (Hz) from SMPLRT_DIV and CONFIG.DLPF_CFG (RM 4.2: the sample
 * rate is 1 kHz / (1 + div) with the DLPF on, 8 kHz / (1 + div) without; the accelerometer
 * itself updates at 1 kHz at most). */
static double mpu_rate_hz(const mpu_t *m)
{
    int dlpf = m->regs[0x1A] & 7;
    double rate = ((dlpf == 0 || dlpf == 7) ? 8000.0 : 1000.0) / (1 + m->regs[0x19]);
    return rate > 1000.0 ? 1000.0 : rate;
}

/* Accelerometer -3 dB bandwidth (Hz): CONFIG.DLPF_CFG on the MPU-6050 (RM-MPU-6000A 4.3);
 * ACCEL_CONFIG2 on the MPU-6500 map (ACCEL_FCHOICE_B bit 3 set: 1046 Hz, RM-MPU-6500 4.7). */
static double mpu_bandwidth_hz(const mpu_t *m)
{
    static const double bw6050[8] = {260, 184, 94, 44, 21, 10, 5, 260};
    static const double bw6500[8] = {218.1, 218.1, 99, 44.8, 21.2, 10.2, 5.05, 420};
    if (!m->part6500)
        return bw6050[m->regs[0x1A] & 7];
    if (m->regs[0x1D] & 0x08)
        return 1046.0;
    return bw6500[m->regs[0x1D] & 7];
}

static void mpu_convert(const mpu_t *m, const int16_t in[3], int16_t out[3])
{
    if (!feed_range) {
        memcpy(out, in, 3 * sizeof(int16_t));
        return;
    }
    int range = 2 << ((m->regs[0x1C] >> 3) & 3);
    for (int k = 0; k < 3; k++) {
        double v = (double)in[k] * feed_range / range;
        long c = (long)(v < 0 ? v - 0.5 : v + 0.5); /* round half away, like lround */
        out[k] = (int16_t)(c < -32768 ? -32768 : c > 32767 ? 32767 : c);
    }
}

static uint8_t mpu_read_reg(mpu_t *m, uint8_t reg)
{
    if (reg == 0x3A) {
        int awake = !(m->regs[0x6B] & 0x40);
        int rdy = awake && (m->regs[0x38] & 0x01) && (!m->clocked || m->data_rdy);
        m->data_rdy = 0; /* DATA_RDY_INT clears when INT_STATUS is read (INT_RD_CLEAR = 0) */
        return (uint8_t)((rdy ? 0x01 : 0x00) | (fault_active(FAULT_OFLOW, m->addr) ? 0x10 : 0x00));
    }
    if (reg >= 0x3B && reg <= 0x40) {
        uint16_t v = (uint16_t)m->sample[(reg - 0x3B) / 2];
        return (uint8_t)(((reg - 0x3B) % 2 == 0) ? (v >> 8) : (v & 0xFF));
    }
    return m->regs[reg & 0x7F];
}

static void mpu_latch(mpu_t *m)
{
    if (m->regs[0x6B] & 0x40) { /* asleep: the data registers are not updated */
        memset(m->sample, 0, sizeof m->sample);
        return;
    }
    int16_t raw[3];
    uint64_t row = m->latches;
    if (m->clocked) {
        /* The sensor's own clock: the latest sample at or before now, kept between updates. */
        double period = F_CPU_HZ / (mpu_rate_hz(m) * (1.0 + m->offset));
        double since = (double)(avr->cycle - m->clock_ref) - m->phase_s * F_CPU_HZ;
        int64_t k = since < 0 ? -1 : (int64_t)(since / period);
        if (k < 0) { /* no sample since the clock started: the registers still read 0 */
            fprintf(logf, "clock 0x%02x -1 0\n", m->addr);
            memset(m->sample, 0, sizeof m->sample);
            m->latches++;
            m->repeats++;
            return;
        }
        uint64_t sample_cycle = m->clock_ref + (uint64_t)(m->phase_s * F_CPU_HZ + k * period);
        if (k == m->k_shown)
            m->repeats++;
        else
            m->data_rdy = 1;
        m->k_shown = k;
        row = (uint64_t)((double)sample_cycle / F_CPU_HZ * feed_rate);
        feed_get(&feed, row, m->col, raw);
        mpu_convert(m, raw, m->sample);
        fprintf(logf, "latch 0x%02x %llu %llu\nclock 0x%02x %lld %llu\n", m->addr,
                (unsigned long long)row, (unsigned long long)avr->cycle, m->addr, (long long)k,
                (unsigned long long)sample_cycle);
        m->row_next = row;
    } else {
        feed_get(&feed, row, m->col, raw);
        mpu_convert(m, raw, m->sample);
        fprintf(logf, "latch 0x%02x %llu %llu\n", m->addr, (unsigned long long)row,
                (unsigned long long)avr->cycle);
        m->row_next = row + 1;
    }
    m->latches++;
    uint64_t lo = mpus[0].row_next < mpus[1].row_next ? mpus[0].row_next : mpus[1].row_next;
    feed_trim(&feed, lo);
}

/* A power glitch due on this sensor: back to its power-on state, still acknowledging. */
static void mpu_glitch(mpu_t *m)
{
    for (int i = 0; i < n_faults; i++) {
        fault_t *f = &faults[i];
        if (f->kind == FAULT_SLEEP && f->addr == m->addr && !f->done && sim_seconds() >= f->t0) {
            f->done = 1;
            fprintf(logf, "fault sleep 0x%02x %llu\n", m->addr, (unsigned long long)avr->cycle);
            mpu_reset(m, m->regs[0x75]);
        }
    }
}

static void mpu_ack(mpu_t *m, uint8_t addr8)
{
    avr_raise_irq(m->irq + TWI_IRQ_INPUT, avr_twi_irq_msg(TWI_COND_ACK, addr8, 1));
}

static void mpu_twi_hook(struct avr_irq_t *irq, uint32_t value, void *param)
{
    (void)irq;
    mpu_t *m = (mpu_t *)param;
    avr_twi_msg_irq_t v;
    v.u.v = value;
    uint8_t msg = v.u.twi.msg;

    if (msg & TWI_COND_STOP)
        m->selected = 0;
    if (msg & TWI_COND_START) {
        m->selected = 0;
        if ((v.u.twi.addr >> 1) == m->addr) {
            mpu_glitch(m);
            int power = fault_active(FAULT_NACK, m->addr) || fault_active(FAULT_STUCK, 0);
            int nack = power || fault_active(FAULT_GLITCH, m->addr);
            if (power)
                m->power_lost = 1;
            if (nack != m->nacking) {
                fprintf(logf, "fault nack 0x%02x %s %llu\n", m->addr, nack ? "on" : "off",
                        (unsigned long long)avr->cycle);
                /* A sensor that stopped answering lost its power or its wires: when it
                 * answers again it is in its power-on state (asleep, registers reset). A
                 * glitch (noise on the cable) costs the transfers only. */
                if (!nack && m->power_lost)
                    mpu_reset(m, m->regs[0x75]);
                if (!nack)
                    m->power_lost = 0;
                m->nacking = nack;
            }
            if (nack) {
                m->nacks++;
                return;
            }
            m->selected = 1;
            m->reading = v.u.twi.addr & 1;
            m->index = 0;
            mpu_ack(m, v.u.twi.addr);
            if (m->reading && m->ptr >= 0x3A && m->ptr <= 0x40)
                mpu_latch(m);
        }
    }
    if (!m->selected)
        return;
    if ((msg & TWI_COND_WRITE) && !m->reading) {
        mpu_ack(m, v.u.twi.addr);
        if (m->index == 0) {
            m->ptr = v.u.twi.data & 0x7F;
        } else {
            uint8_t reg = m->ptr;
            m->writes++;
            fprintf(logf, "write 0x%02x 0x%02x 0x%02x %llu\n", m->addr, reg, v.u.twi.data,
                    (unsigned long long)avr->cycle);
            if (reg == 0x6B && (v.u.twi.data & 0x80)) { /* DEVICE_RESET */
                mpu_reset(m, m->regs[0x75]);
            } else if (reg != 0x75 && reg != 0x3A && !(reg >= 0x3B && reg <= 0x40)) {
                int was_asleep = (m->regs[0x6B] & 0x40) != 0;
                m->regs[reg] = v.u.twi.data;
                /* Woken, or its rate set: the sample clock starts again from here. */
                if ((reg == 0x6B && was_asleep && !(v.u.twi.data & 0x40)) || reg == 0x19 ||
                    reg == 0x1A) {
                    m->clock_ref = avr->cycle;
                    m->k_shown = -1;
                }
            }
            m->ptr = (uint8_t)((m->ptr + 1) & 0x7F);
        }
        m->index++;
    }
    if ((msg & TWI_COND_READ) && m->reading) {
        uint8_t data = mpu_read_reg(m, m->ptr);
        avr_raise_irq(m->irq + TWI_IRQ_INPUT, avr_twi_irq_msg(TWI_COND_READ, v.u.twi.addr, data));
        m->ptr = (uint8_t)((m->ptr + 1) & 0x7F);
        m->index++;
    }
}

static const char *mpu_irq_names[2] = {"8>mpu6050.out", "32<mpu6050.in"};

static void mpu_attach(mpu_t *m, uint8_t addr, int col, uint8_t whoami)
{
    memset(m, 0, sizeof *m);
    m->addr = addr;
    m->col = col;
    mpu_reset(m, whoami);
    m->irq = avr_alloc_irq(&avr->irq_pool, 0, 2, mpu_irq_names);
    avr_irq_register_notify(m->irq + TWI_IRQ_OUTPUT, mpu_twi_hook, m);
    avr_connect_irq(m->irq + TWI_IRQ_INPUT, avr_io_getirq(avr, AVR_IOCTL_TWI_GETIRQ(0), TWI_IRQ_INPUT));
    avr_connect_irq(avr_io_getirq(avr, AVR_IOCTL_TWI_GETIRQ(0), TWI_IRQ_OUTPUT), m->irq + TWI_IRQ_OUTPUT);
}

/* ---- stuck bus: TWCR writes do not reach the TWI while the fault lasts --------------------- */
static avr_io_write_t twcr_write_orig;
static void *twcr_param_orig;
static int stuck_logged;
static uint64_t stuck_dropped;

/* SDA (PC4) as the firmware's bus-clear code reads it: low while the bus is stuck (a slave
 * holds it), whatever the UNO's pull-up says; PINC reads are wrapped for that. SCL (PC5)
 * falling edges driven by the firmware are counted (its bus-clear pulses). */
#define PINC_ADDR 0x26
static avr_io_read_t pinc_read_orig;
static void *pinc_param_orig;
static uint64_t scl_falls;

static uint8_t pinc_read_hook(struct avr_t *a, avr_io_addr_t addr, void *param)
{
    (void)param;
    uint8_t v = pinc_read_orig ? pinc_read_orig(a, addr, pinc_param_orig) : a->data[addr];
    if (fault_active(FAULT_STUCK, 0))
        v &= (uint8_t)~(1u << 4);
    return v;
}
static int scl_level = -1;

static void scl_hook(struct avr_irq_t *irq, uint32_t value, void *param)
{
    (void)irq;
    (void)param;
    if (scl_level == 1 && value == 0) {
        scl_falls++;
        fprintf(logf, "scl_fall %llu\n", (unsigned long long)avr->cycle);
    }
    scl_level = (int)value;
}

static void twcr_write_hook(struct avr_t *a, avr_io_addr_t addr, uint8_t v, void *param)
{
    (void)param;
    int stuck = fault_active(FAULT_STUCK, 0);
    if (stuck != stuck_logged) {
        fprintf(logf, "fault stuck %s %llu\n", stuck ? "on" : "off", (unsigned long long)a->cycle);
        stuck_logged = stuck;
        if (!stuck) {
            /* The bus is free again. The firmware's Wire timeout reset (twi_disable, TWEN=0)
             * was among the writes that never reached the TWI: deliver it now, so the TWI
             * starts from a clean state as the real one would. */
            twcr_write_orig(a, addr, 0x00, twcr_param_orig);
        }
    }
    if (stuck) {
        stuck_dropped++;
        return; /* SDA held low: no START, no byte ever completes; TWINT never rises */
    }
    twcr_write_orig(a, addr, v, twcr_param_orig);
}

/* ---- UART0 -> pty / file -------------------------------------------------------------------- */
static int pty_master = -1, pty_slave = -1;
static uint8_t ring[PTY_RING];
static size_t ring_head, ring_len;
static uint64_t uart_bytes, pty_dropped, frames_seen;
static FILE *uart_out, *frame_times;

static void uart_byte_hook(struct avr_irq_t *irq, uint32_t value, void *param)
{
    (void)irq;
    (void)param;
    uint8_t b = (uint8_t)value;
    uart_bytes++;
    if (uart_out)
        fputc(b, uart_out);
    if (b == 0) {
        frames_seen++;
        if (frame_times)
            fprintf(frame_times, "%llu\n", (unsigned long long)avr->cycle);
    }
    if (pty_master >= 0) {
        if (ring_len == PTY_RING) { /* nobody reads: drop the oldest, like a full HC-05 */
            ring_head = (ring_head + 1) % PTY_RING;
            ring_len--;
            pty_dropped++;
        }
        ring[(ring_head + ring_len) % PTY_RING] = b;
        ring_len++;
    }
}

static void pty_flush(void)
{
    while (pty_master >= 0 && ring_len) {
        size_t chunk = ring_len;
        if (ring_head + chunk > PTY_RING)
            chunk = PTY_RING - ring_head;
        ssize_t w = write(pty_master, ring + ring_head, chunk);
        if (w <= 0) {
            if (w < 0 && errno == EINTR)
                continue;
            /* EAGAIN: the kernel buffer is full (nobody reads); keep the ring */
            if (w < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EIO)
                perror("tuktuk_sim: pty write");
            return;
        }
        ring_head = (ring_head + (size_t)w) % PTY_RING;
        ring_len -= (size_t)w;
    }
}

static void pty_drain_input(void)
{
    /* Bytes the host sends (none expected) are read and ignored so the pty never fills. */
    uint8_t buf[256];
    while (pty_master >= 0 && read(pty_master, buf, sizeof buf) > 0) {
    }
}

/* ---- profiling marks (GPIOR0 writes of the TT_PROFILE build) -------------------------------- */
typedef struct {
    uint64_t count, sum, min, max;
} stat_t;
static stat_t stage_stats[16];   /* stage k = cycles from mark k-1 to mark k */
static stat_t period_stats;      /* mark 1 to mark 1: the sample clock */
static uint64_t last_mark_cycle, last_sample_cycle;
static uint8_t last_mark;

static void stat_add(stat_t *s, uint64_t v)
{
    if (!s->count || v < s->min)
        s->min = v;
    if (v > s->max)
        s->max = v;
    s->count++;
    s->sum += v;
}

static void gpior0_hook(struct avr_t *a, avr_io_addr_t addr, uint8_t v, void *param)
{
    (void)param;
    a->data[addr] = v;
    uint64_t now = a->cycle;
    if (v == 1) {
        if (last_sample_cycle)
            stat_add(&period_stats, now - last_sample_cycle);
        last_sample_cycle = now;
    } else if (v < 16 && last_mark == v - 1) {
        stat_add(&stage_stats[v], now - last_mark_cycle);
    }
    last_mark = v;
    last_mark_cycle = now;
}

/* Interrupt service routines, timed from the vector fetch to the reti that sets I again
 * (Arduino ISRs do not nest). Byte addresses of the ATmega328P vectors (4 bytes each). */
typedef struct {
    const char *name;
    uint32_t vector_pc;
    stat_t stat;
} isr_prof_t;
static isr_prof_t isrs[] = {
    {"isr_usart_udre", 19 * 4, {0, 0, 0, 0}},
    {"isr_twi", 24 * 4, {0, 0, 0, 0}},
    {"isr_timer0_ovf", 16 * 4, {0, 0, 0, 0}},
};
static int isr_active = -1;
static uint64_t isr_start;

static void isr_track(void)
{
    if (isr_active < 0) {
        for (int i = 0; i < (int)(sizeof isrs / sizeof isrs[0]); i++)
            if (avr->pc == isrs[i].vector_pc) {
                isr_active = i;
                isr_start = avr->cycle;
                return;
            }
    } else if (avr->sreg[S_I]) {
        stat_add(&isrs[isr_active].stat, avr->cycle - isr_start);
        isr_active = -1;
    }
}

static void print_stat(const char *name, const stat_t *s)
{
    if (!s->count)
        return;
    fprintf(logf, "profile %s count %llu mean_cycles %.1f min %llu max %llu mean_us %.2f\n", name,
            (unsigned long long)s->count, (double)s->sum / s->count, (unsigned long long)s->min,
            (unsigned long long)s->max, (double)s->sum / s->count * 1e6 / F_CPU_HZ);
}

/* ---- pokes: set a RAM variable at a simulated time (e.g. micros() near its wrap) ------------- */
#define MAX_POKES 8
typedef struct {
    uint32_t addr; /* data-space address (avr-nm prints 0x800000 + addr) */
    int size;
    uint32_t value;
    double t;
    int done;
} poke_t;
static poke_t pokes[MAX_POKES];
static int n_pokes;

static int parse_poke(const char *spec)
{
    unsigned long addr, value;
    int size;
    double t;
    if (n_pokes == MAX_POKES || sscanf(spec, "%lx:%d:%lu@%lf", &addr, &size, &value, &t) != 4 ||
        (size != 1 && size != 2 && size != 4))
        return -1;
    pokes[n_pokes].addr = (uint32_t)(addr & 0xFFFF);
    pokes[n_pokes].size = size;
    pokes[n_pokes].value = (uint32_t)value;
    pokes[n_pokes].t = t;
    pokes[n_pokes].done = 0;
    n_pokes++;
    return 0;
}

static void apply_pokes(void)
{
    for (int i = 0; i < n_pokes; i++) {
        poke_t *p = &pokes[i];
        if (p->done || sim_seconds() < p->t || p->addr + p->size > avr->ramend + 1u)
            continue;
        for (int b = 0; b < p->size; b++) /* little-endian, as avr-gcc lays out integers */
            avr->data[p->addr + b] = (uint8_t)(p->value >> (8 * b));
        p->done = 1;
        fprintf(logf, "poke 0x%04x %d %lu %llu\n", p->addr, p->size, (unsigned long)p->value,
                (unsigned long long)avr->cycle);
    }
}

/* ---- main ---------------------------------------------------------------------------------- */
static volatile sig_atomic_t stop_requested;
static void on_signal(int sig) { (void)sig; stop_requested = 1; }

static double parse_time(const char *s)
{
    if (strcmp(s, "inf") == 0)
        return 1e300;
    return atof(s);
}

static int parse_fault(const char *spec)
{
    char kind[16];
    unsigned addr = 0;
    char t0[32], t1[32];
    if (n_faults == MAX_FAULTS)
        return -1;
    fault_t *f = &faults[n_faults];
    if (sscanf(spec, "%15[a-z]:", kind) != 1)
        return -1;
    if (strcmp(kind, "stuck") == 0) {
        if (sscanf(spec, "stuck:%31[^:]:%31s", t0, t1) != 2)
            return -1;
        f->kind = FAULT_STUCK;
    } else if (strcmp(kind, "sleep") == 0) {
        if (sscanf(spec, "sleep:%x:%31s", &addr, t0) != 2)
            return -1;
        f->kind = FAULT_SLEEP;
        strcpy(t1, "inf");
    } else if (strcmp(kind, "nack") == 0 || strcmp(kind, "oflow") == 0 ||
               strcmp(kind, "glitch") == 0) {
        if (sscanf(spec + strlen(kind), ":%x:%31[^:]:%31s", &addr, t0, t1) != 3)
            return -1;
        f->kind = kind[0] == 'n' ? FAULT_NACK : kind[0] == 'o' ? FAULT_OFLOW : FAULT_GLITCH;
    } else {
        return -1;
    }
    f->addr = (uint8_t)addr;
    f->t0 = parse_time(t0);
    f->t1 = parse_time(t1);
    f->done = 0;
    n_faults++;
    return 0;
}

static void usage(void)
{
    fprintf(stderr,
            "usage: tuktuk_sim [--feed FILE|-] [--seconds S] [--realtime] [--no-pty]\n"
            "                  [--uart-out FILE] [--log FILE] [--frame-times FILE]\n"
            "                  [--fault nack:ADDR:T0:T1 | stuck:T0:T1 | oflow:ADDR:T0:T1 |\n"
            "                           sleep:ADDR:T | glitch:ADDR:T0:T1]...\n"
            "                  [--whoami ADDR:VALUE] [--part ADDR:6500] [--profile-isr]\n"
            "                  [--clock ADDR:OFFSET[:PHASE_MS]]... [--feed-rate HZ]\n"
            "                  [--feed-range G]\n"
            "                  [--poke ADDR:SIZE:VALUE@T]... FIRMWARE.elf\n");
    exit(2);
}

/* Longer than 80 lines: the option parser, the wiring of the virtual parts to the simulated
 * UNO and the run loop, one straight sequence with no branch worth its own function. */
int main(int argc, char **argv)
{
    const char *elf = NULL, *feed_path = NULL, *log_path = NULL;
    double seconds = 0;
    int realtime = 0, use_pty = 1, profile_isr = 0;
    uint8_t whoami[2] = {0x68, 0x68};
    int whoami_given[2] = {0, 0}, part6500[2] = {0, 0}, clocked[2] = {0, 0};
    double offset[2] = {0, 0}, phase_ms[2] = {0, 0};
    logf = stderr;

    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        const char *val = (i + 1 < argc) ? argv[i + 1] : NULL;
        if (!strcmp(a, "--feed") && val) { feed_path = val; i++; }
        else if (!strcmp(a, "--seconds") && val) { seconds = atof(val); i++; }
        else if (!strcmp(a, "--realtime")) realtime = 1;
        else if (!strcmp(a, "--profile-isr")) profile_isr = 1;
        else if (!strcmp(a, "--no-pty")) use_pty = 0;
        else if (!strcmp(a, "--uart-out") && val) {
            uart_out = fopen(val, "wb");
            if (!uart_out) { perror(val); return 1; }
            i++;
        } else if (!strcmp(a, "--frame-times") && val) {
            frame_times = fopen(val, "w");
            if (!frame_times) { perror(val); return 1; }
            i++;
        } else if (!strcmp(a, "--log") && val) { log_path = val; i++; }
        else if (!strcmp(a, "--fault") && val) {
            if (parse_fault(val) != 0) {
                fprintf(stderr, "tuktuk_sim: bad --fault %s\n", val);
                usage();
            }
            i++;
        } else if (!strcmp(a, "--poke") && val) {
            if (parse_poke(val) != 0) {
                fprintf(stderr, "tuktuk_sim: bad --poke %s (ADDR:SIZE:VALUE@T)\n", val);
                usage();
            }
            i++;
        } else if (!strcmp(a, "--whoami") && val) {
            unsigned ad, wv;
            if (sscanf(val, "%x:%x", &ad, &wv) != 2 || (ad != 0x68 && ad != 0x69)) usage();
            whoami[ad - 0x68] = (uint8_t)wv;
            whoami_given[ad - 0x68] = 1;
            i++;
        } else if (!strcmp(a, "--part") && val) {
            unsigned ad;
            if (sscanf(val, "%x:6500", &ad) != 1 || (ad != 0x68 && ad != 0x69)) usage();
            part6500[ad - 0x68] = 1;
            i++;
        } else if (!strcmp(a, "--clock") && val) {
            unsigned ad;
            double off = 0, ph = 0;
            int got = sscanf(val, "%x:%lf:%lf", &ad, &off, &ph);
            if (got < 2 || (ad != 0x68 && ad != 0x69) || off <= -0.5 || off >= 0.5 || ph < 0)
                usage();
            clocked[ad - 0x68] = 1;
            offset[ad - 0x68] = off;
            phase_ms[ad - 0x68] = ph;
            i++;
        } else if (!strcmp(a, "--feed-rate") && val) {
            feed_rate = atof(val);
            if (!(feed_rate > 0)) usage();
            i++;
        } else if (!strcmp(a, "--feed-range") && val) {
            feed_range = atoi(val);
            if (feed_range != 2 && feed_range != 4 && feed_range != 8 && feed_range != 16) usage();
            i++;
        } else if (a[0] == '-') {
            usage();
        } else {
            elf = a;
        }
    }
    if (!elf)
        usage();
    if (log_path) {
        logf = fopen(log_path, "w");
        if (!logf) { perror(log_path); return 1; }
    }
    setvbuf(logf, NULL, _IOFBF, 1 << 16);

    if (feed_path) {
        feed.f = strcmp(feed_path, "-") == 0 ? stdin : fopen(feed_path, "r");
        if (!feed.f) { perror(feed_path); return 1; }
    } else {
        feed.eof = 1; /* no feed: at rest, z up, +1 g at +-4 g */
        int16_t rest[6] = {0, 0, 8192, 0, 0, 8192};
        memcpy(feed.last, rest, sizeof rest);
    }

    elf_firmware_t fw;
    memset(&fw, 0, sizeof fw);
    if (elf_read_firmware(elf, &fw) != 0) {
        fprintf(stderr, "tuktuk_sim: cannot read %s\n", elf);
        return 1;
    }
    strcpy(fw.mmcu, "atmega328p");
    fw.frequency = F_CPU_HZ;
    avr = avr_make_mcu_by_name(fw.mmcu);
    if (!avr) {
        fprintf(stderr, "tuktuk_sim: no atmega328p core in libsimavr\n");
        return 1;
    }
    avr_init(avr);
    avr_load_firmware(avr, &fw);
    avr->frequency = F_CPU_HZ;
    avr->log = 0;

    for (int k = 0; k < 2; k++) {
        if (part6500[k] && !whoami_given[k])
            whoami[k] = 0x70;
        mpu_attach(&mpus[k], (uint8_t)(0x68 + k), 3 * k, whoami[k]);
        mpus[k].part6500 = part6500[k];
        mpus[k].clocked = clocked[k];
        mpus[k].offset = offset[k];
        mpus[k].phase_s = phase_ms[k] / 1000.0;
    }

    /* Wrap the TWI's TWCR write handler (stuck-bus fault). */
    twcr_write_orig = avr->io[AVR_DATA_TO_IO(TWCR_ADDR)].w.c;
    twcr_param_orig = avr->io[AVR_DATA_TO_IO(TWCR_ADDR)].w.param;
    if (!twcr_write_orig) {
        fprintf(stderr, "tuktuk_sim: TWI not found at TWCR\n");
        return 1;
    }
    avr->io[AVR_DATA_TO_IO(TWCR_ADDR)].w.c = twcr_write_hook;
    avr_register_io_write(avr, GPIOR0_ADDR, gpior0_hook, NULL);
    pinc_read_orig = avr->io[AVR_DATA_TO_IO(PINC_ADDR)].r.c;
    pinc_param_orig = avr->io[AVR_DATA_TO_IO(PINC_ADDR)].r.param;
    avr->io[AVR_DATA_TO_IO(PINC_ADDR)].r.c = pinc_read_hook;
    avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_IOPORT_GETIRQ('C'), IOPORT_IRQ_PIN5),
                            scl_hook, NULL);

    /* UART0: binary bytes to us, not the simavr console. */
    uint32_t flags = 0;
    avr_ioctl(avr, AVR_IOCTL_UART_GET_FLAGS('0'), &flags);
    flags &= ~AVR_UART_FLAG_STDIO;
    avr_ioctl(avr, AVR_IOCTL_UART_SET_FLAGS('0'), &flags);
    avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUTPUT),
                            uart_byte_hook, NULL);

    if (use_pty) {
        char name[128];
        struct termios tio;
        if (openpty(&pty_master, &pty_slave, name, NULL, NULL) < 0) {
            perror("tuktuk_sim: openpty");
            return 1;
        }
        /* Raw on both ends: binary frames, no echo, no CR/LF translation. The harness keeps the
         * slave open so the pty survives the host closing and reopening it. */
        tcgetattr(pty_slave, &tio);
        cfmakeraw(&tio);
        cfsetispeed(&tio, B115200);
        cfsetospeed(&tio, B115200);
        tcsetattr(pty_slave, TCSANOW, &tio);
        fcntl(pty_master, F_SETFL, fcntl(pty_master, F_GETFL) | O_NONBLOCK);
        printf("pty %s\n", name);
        fflush(stdout);
    }
    printf("firmware %s\n", elf);
    fflush(stdout);

    signal(SIGINT, on_signal);
    signal(SIGTERM, on_signal);
    /* Never outlive the launcher (tuktuk simulate --firmware killed by SIGTERM or SIGKILL). */
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (getppid() == 1)
        stop_requested = 1;
    signal(SIGPIPE, SIG_IGN);

    uint64_t limit = seconds > 0 ? (uint64_t)(seconds * F_CPU_HZ) : UINT64_MAX;
    uint64_t next_service = 0;
    const uint64_t service_every = F_CPU_HZ / 1000; /* 1 ms of simulated time */
    struct timespec wall0;
    clock_gettime(CLOCK_MONOTONIC, &wall0);
    int state = cpu_Running;
    while (!stop_requested) {
        state = avr_run(avr);
        if (state == cpu_Done || state == cpu_Crashed)
            break;
        if (profile_isr)
            isr_track();
        if (avr->cycle >= next_service) {
            next_service = avr->cycle + service_every;
            if (avr->cycle >= limit)
                break;
            pty_flush();
            pty_drain_input();
            if (n_pokes)
                apply_pokes();
            if (realtime) {
                struct timespec now;
                clock_gettime(CLOCK_MONOTONIC, &now);
                double wall = (now.tv_sec - wall0.tv_sec) + (now.tv_nsec - wall0.tv_nsec) * 1e-9;
                double ahead = sim_seconds() - wall;
                if (ahead < -0.05) {
                    /* Behind the wall clock (the feed made us wait, or the host is busy):
                     * carry on from now rather than burst to catch up, as a real UNO would
                     * never send faster than its line. */
                    double lag = -ahead;
                    wall0.tv_sec += (time_t)lag;
                    wall0.tv_nsec += (long)((lag - (double)(time_t)lag) * 1e9);
                    if (wall0.tv_nsec >= 1000000000L) {
                        wall0.tv_sec++;
                        wall0.tv_nsec -= 1000000000L;
                    }
                } else if (ahead > 0.002) {
                    struct timespec d = {0, (long)(ahead * 1e9)};
                    nanosleep(&d, NULL);
                }
            }
        }
    }
    pty_flush();
    struct timespec wall1;
    clock_gettime(CLOCK_MONOTONIC, &wall1);
    double wall = (wall1.tv_sec - wall0.tv_sec) + (wall1.tv_nsec - wall0.tv_nsec) * 1e-9;

    print_stat("seat_i2c", &stage_stats[2]);
    print_stat("diff_i2c", &stage_stats[3]);
    print_stat("frame_build", &stage_stats[4]);
    print_stat("uart_enqueue", &stage_stats[5]);
    print_stat("crc20", &stage_stats[11]);
    print_stat("cobs22", &stage_stats[12]);
    print_stat("build_sample", &stage_stats[13]);
    print_stat("sample_period", &period_stats);
    for (int i = 0; i < (int)(sizeof isrs / sizeof isrs[0]); i++)
        print_stat(isrs[i].name, &isrs[i].stat);
    fprintf(logf,
            "summary cycles %llu sim_seconds %.6f wall_seconds %.3f state %d uart_bytes %llu "
            "frames %llu pty_dropped %llu latches_seat %llu latches_diff %llu writes_seat %llu "
            "writes_diff %llu nacks_seat %llu nacks_diff %llu stuck_twcr_writes %llu "
            "scl_falls %llu accel_bw_seat %.2f accel_bw_diff %.2f accel_rate_seat %.1f "
            "accel_rate_diff %.1f repeats_seat %llu repeats_diff %llu wdtcsr %u\n",
            (unsigned long long)avr->cycle, sim_seconds(), wall, state,
            (unsigned long long)uart_bytes, (unsigned long long)frames_seen,
            (unsigned long long)pty_dropped, (unsigned long long)mpus[0].latches,
            (unsigned long long)mpus[1].latches, (unsigned long long)mpus[0].writes,
            (unsigned long long)mpus[1].writes, (unsigned long long)mpus[0].nacks,
            (unsigned long long)mpus[1].nacks, (unsigned long long)stuck_dropped,
            (unsigned long long)scl_falls, mpu_bandwidth_hz(&mpus[0]), mpu_bandwidth_hz(&mpus[1]),
            mpu_rate_hz(&mpus[0]), mpu_rate_hz(&mpus[1]), (unsigned long long)mpus[0].repeats,
            (unsigned long long)mpus[1].repeats, (unsigned)avr->data[WDTCSR_ADDR]);
    fflush(logf);
    if (uart_out)
        fclose(uart_out);
    if (frame_times)
        fclose(frame_times);
    return (state == cpu_Crashed) ? 1 : 0;
}
