/* The FMU states a host holds, and their serialized form.
 *
 * A state the host holds is a box of ours around pythonfmu's, kept per instance. The handle the
 * host gets is not the box's address but a number this loader never hands out twice (a
 * generation), so a freed state is refused even when its memory has been reused for another, and a
 * state of another instance is refused before pythonfmu could read it.
 *
 * Serialized states travel (a host may keep them in a file), so their bytes are checked before
 * pythonfmu sees them. They are a header of ours and the model's bytes (fmus/state_codec.py: numbers,
 * text and arrays, read without pickle). The header, little-endian:
 *
 *   0   8  magic "ARESIST2"
 *   8   4  header format version (2)
 *  12   4  header length (160)
 *  16   8  total length, header and payload
 *  24   4  the instance's FMI state when the state was taken (one state bit)
 *  28   4  CRC-32 of all the bytes, this field taken as zero
 *  32  64  the FMU's GUID, NUL-padded
 *  96  64  the name of the instance that took it, NUL-padded (a state may be restored into another
 *          instance of the same FMU: that is what serialization is for)
 *
 * Refused with fmi2Error and one message, the instance unchanged: bytes of another format or FMU,
 * a buffer shorter than the length the header gives (a longer one is read up to that length),
 * damaged bytes (the CRC), a state word that is not a state in which a state can be taken, model
 * bytes the model refuses, checked whole before pythonfmu reads them (model_refusals.c), and, for
 * fmi2SerializeFMUstate, a buffer smaller than fmi2SerializedFMUstateSize said.
 */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "guard.h"
#include "model_ref.h"

static const char MAGIC[8] = {'A', 'R', 'E', 'S', 'I', 'S', 'T', '2'};
#define VERSION 2u
#define HEADER 160u
#define GUID_AT 32
#define NAME_AT 96
#define FIELD 64

/* Handles live in a range no user-space pointer of a 64-bit process can take. */
static uint64_t g_generation;
#define HANDLE_BASE ((uint64_t)0xA5E5 << 48)

static uint32_t crc32_of(const unsigned char *p, size_t n, uint32_t crc)
{
    crc = ~crc;
    for (size_t k = 0; k < n; k++) {
        crc ^= p[k];
        for (int b = 0; b < 8; b++) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
    }
    return ~crc;
}

/* CRC of a serialized state with its CRC field read as zero. */
static uint32_t state_crc(const unsigned char *bytes, size_t size)
{
    static const unsigned char zero[4] = {0, 0, 0, 0};
    uint32_t crc = crc32_of(bytes, 28, 0);
    crc = crc32_of(zero, 4, crc);
    return crc32_of(bytes + 32, size - 32, crc);
}

static void put_u32(unsigned char *p, uint32_t v) { for (int k = 0; k < 4; k++) p[k] = (unsigned char)(v >> (8 * k)); }
static void put_u64(unsigned char *p, uint64_t v) { for (int k = 0; k < 8; k++) p[k] = (unsigned char)(v >> (8 * k)); }
static uint32_t get_u32(const unsigned char *p)
{
    uint32_t v = 0;
    for (int k = 3; k >= 0; k--) v = v << 8 | p[k];
    return v;
}
static uint64_t get_u64(const unsigned char *p)
{
    uint64_t v = 0;
    for (int k = 7; k >= 0; k--) v = v << 8 | p[k];
    return v;
}

static Box *find_box(Instance *m, const void *state)
{
    for (Box *b = m->boxes; b; b = b->next)
        if ((const void *)b->handle == state) return b;
    return NULL;
}

static Box *state_of(Instance *m, fmi2FMUstate state, const char *function)
{
    Box *b = state ? find_box(m, state) : NULL;
    if (!b)
        log_error(m, "%s: %p is not a live FMU state of the instance '%s' (freed, of another instance, or "
                  "never one)", function, (void *)state, m->name);
    return b;
}

/* Put pythonfmu's new state `fresh` into box b (a new box if b is NULL) and hand it to the host. */
static fmi2Status keep(Instance *m, Box *b, fmi2FMUstate fresh, int machine, fmi2FMUstate *state,
                       fmi2Status status, const char *function)
{
    if (!b) {
        if (!(b = calloc(1, sizeof *b))) {
            g_inner.FreeFMUstate(m->inner, &fresh);
            log_error(m, "%s: out of memory", function);
            return fmi2Error;
        }
        b->handle = (fmi2FMUstate)(uintptr_t)(HANDLE_BASE | __atomic_add_fetch(&g_generation, 1, __ATOMIC_RELAXED));
        b->owner = m;
        b->next = m->boxes;
        m->boxes = b;
    } else {
        g_inner.FreeFMUstate(m->inner, &b->inner);
    }
    b->inner = fresh;
    b->machine = machine;
    b->inner_size = 0;
    *state = b->handle;
    return status;
}

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *state)
{
    Instance *m = checked(c, "fmi2GetFMUstate", M_FMU_STATE);
    if (!m) return fmi2Error;
    if (!state) {
        log_error(m, "fmi2GetFMUstate: NULL pointer for the state");
        return fmi2Error;
    }
    Box *b = NULL;
    if (*state && !(b = state_of(m, *state, "fmi2GetFMUstate"))) return fmi2Error;
    fmi2FMUstate fresh = NULL;
    fmi2Status status = g_inner.GetFMUstate(m->inner, &fresh);
    if (status > fmi2Warning) return after(m, status, 0);
    return keep(m, b, fresh, m->state, state, status, "fmi2GetFMUstate");
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state)
{
    Instance *m = checked(c, "fmi2SetFMUstate", M_FMU_STATE);
    if (!m) return fmi2Error;
    Box *b = state_of(m, state, "fmi2SetFMUstate");
    if (!b) return fmi2Error;
    return after(m, g_inner.SetFMUstate(m->inner, b->inner), b->machine);
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *state)
{
    Instance *m = checked(c, "fmi2FreeFMUstate", M_FMU_STATE);
    if (!m) return fmi2Error;
    if (!state || !*state) return fmi2OK; /* nothing to free: the call has no effect */
    Box *b = state_of(m, *state, "fmi2FreeFMUstate");
    if (!b) return fmi2Error;
    for (Box **p = &m->boxes; *p; p = &(*p)->next) {
        if (*p == b) {
            *p = b->next;
            break;
        }
    }
    fmi2Status status = g_inner.FreeFMUstate(m->inner, &b->inner);
    free(b);
    *state = NULL;
    return after(m, status, 0);
}

/* pythonfmu's serialized size of the state in box b, asked once per state. */
static fmi2Status inner_size(Instance *m, Box *b)
{
    if (b->inner_size) return fmi2OK;
    size_t size = 0;
    fmi2Status status = g_inner.SerializedFMUstateSize(m->inner, b->inner, &size);
    if (status <= fmi2Warning) b->inner_size = size;
    return status;
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate state, size_t *size)
{
    Instance *m = checked(c, "fmi2SerializedFMUstateSize", M_FMU_STATE);
    if (!m) return fmi2Error;
    Box *b = state_of(m, state, "fmi2SerializedFMUstateSize");
    if (!b) return fmi2Error;
    if (!size) {
        log_error(m, "fmi2SerializedFMUstateSize: NULL pointer for the size");
        return fmi2Error;
    }
    fmi2Status status = inner_size(m, b);
    if (status > fmi2Warning) return after(m, status, 0);
    *size = b->inner_size + HEADER;
    return status;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate state, fmi2Byte bytes[], size_t size)
{
    Instance *m = checked(c, "fmi2SerializeFMUstate", M_FMU_STATE);
    if (!m) return fmi2Error;
    Box *b = state_of(m, state, "fmi2SerializeFMUstate");
    if (!b) return fmi2Error;
    fmi2Status status = inner_size(m, b);
    if (status > fmi2Warning) return after(m, status, 0);
    size_t total = b->inner_size + HEADER;
    if (!bytes || size < total) {
        log_error(m, "fmi2SerializeFMUstate: a buffer of %zu bytes for a state of %zu bytes (the size "
                  "fmi2SerializedFMUstateSize gives)", bytes ? size : (size_t)0, total);
        return fmi2Error;
    }
    unsigned char *out = (unsigned char *)bytes;
    memset(out, 0, HEADER);
    memcpy(out, MAGIC, 8);
    put_u32(out + 8, VERSION);
    put_u32(out + 12, HEADER);
    put_u64(out + 16, (uint64_t)total);
    put_u32(out + 24, (uint32_t)b->machine);
    strncpy((char *)out + GUID_AT, m->cfg->guid, FIELD - 1);
    strncpy((char *)out + NAME_AT, m->name, FIELD - 1);
    status = g_inner.SerializeFMUstate(m->inner, b->inner, bytes + HEADER, b->inner_size);
    if (status > fmi2Warning) return after(m, status, 0);
    put_u32(out + 28, state_crc(out, total));
    return status;
}

/* Why `bytes` are not a state of this FMU, or NULL. */
static const char *refusal(const Instance *m, const unsigned char *bytes, size_t size, int *machine,
                           size_t *total_out)
{
    if (!bytes || size < HEADER || memcmp(bytes, MAGIC, 8) != 0) return "they are not a state serialized by an Ares-I FMU";
    if (get_u32(bytes + 8) != VERSION || get_u32(bytes + 12) != HEADER) return "their format version is not this FMU's";
    uint64_t total = get_u64(bytes + 16);
    if (total < HEADER || total > (uint64_t)size) return "they are shorter than the state they begin (cut short)";
    if (get_u32(bytes + 28) != state_crc(bytes, (size_t)total)) return "they were altered (CRC-32 mismatch)";
    char guid[FIELD];
    memcpy(guid, bytes + GUID_AT, FIELD);
    guid[FIELD - 1] = '\0';
    if (strcmp(guid, m->cfg->guid) != 0) return "they are a state of another FMU or build (another GUID)";
    uint32_t word = get_u32(bytes + 24);
    if (word == 0 || (word & (word - 1)) != 0 || !(word & (uint32_t)M_FMU_STATE))
        return "their FMI state word is not a state in which a state can be taken";
    *machine = (int)word;
    *total_out = (size_t)total;
    return NULL;
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte bytes[], size_t size, fmi2FMUstate *state)
{
    Instance *m = checked(c, "fmi2DeSerializeFMUstate", M_FMU_STATE);
    if (!m) return fmi2Error;
    if (!state) {
        log_error(m, "fmi2DeSerializeFMUstate: NULL pointer for the state");
        return fmi2Error;
    }
    int machine = 0;
    size_t total = 0; /* a host may hand back a larger buffer: what follows the state is ignored */
    const char *why = refusal(m, (const unsigned char *)bytes, size, &machine, &total);
    if (why) {
        log_error(m, "fmi2DeSerializeFMUstate: the %zu bytes are refused: %s", bytes ? size : (size_t)0, why);
        return fmi2Error;
    }
    Box *b = NULL;
    if (*state && !(b = state_of(m, *state, "fmi2DeSerializeFMUstate"))) return fmi2Error;
    char model_why[700];
    if (model_state_refusal(m, (const unsigned char *)bytes + HEADER, total - HEADER, machine, model_why,
                            sizeof model_why) == 1) {
        log_error(m, "fmi2DeSerializeFMUstate: the %zu bytes are refused: %s", size, model_why);
        return fmi2Error;
    }
    fmi2FMUstate fresh = NULL;
    fmi2Status status = g_inner.DeSerializeFMUstate(m->inner, bytes + HEADER, total - HEADER, &fresh);
    if (status > fmi2Warning) return after(m, status, 0);
    return keep(m, b, fresh, machine, state, status, "fmi2DeSerializeFMUstate");
}
