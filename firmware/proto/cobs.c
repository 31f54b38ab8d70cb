/* Consistent Overhead Byte Stuffing: removes every 0x00 so that 0x00 can end a frame.
 * Each block is a code byte c (1..255) followed by c-1 data bytes; a block with c < 255 stands
 * for its data and one 0x00, except at the very end of the frame. */
#include "fixel/proto.h"

size_t proto_cobs_encode(const uint8_t *in, size_t n, uint8_t *out, size_t out_cap)
{
    size_t code_at = 0, o = 1, i;
    uint8_t code = 1;
    /* Worst case: one code byte per 254 data bytes, plus the first. Checked once up front. */
    if (out_cap < n + n / 254u + 1u)
        return 0;
    for (i = 0; i < n; i++) {
        if (in[i] == 0) {
            out[code_at] = code;
            code_at = o++;
            code = 1;
        } else {
            out[o++] = in[i];
            if (++code == 0xFF) {
                out[code_at] = code;
                code_at = o++;
                code = 1;
            }
        }
    }
    out[code_at] = code;
    return o;
}

int32_t proto_cobs_decode(const uint8_t *in, size_t n, uint8_t *out, size_t out_cap)
{
    size_t i = 0, o = 0;
    if (n > (size_t)INT32_MAX)
        return -1;
    while (i < n) {
        uint8_t code = in[i++];
        size_t k;
        if (code == 0)
            return -1;
        if ((size_t)(code - 1) > n - i)
            return -1;
        for (k = 1; k < code; k++) {
            uint8_t b = in[i++];
            if (b == 0 || o >= out_cap)
                return -1;
            out[o++] = b;
        }
        if (code != 0xFF && i < n) {
            if (o >= out_cap)
                return -1;
            out[o++] = 0;
        }
    }
    return (int32_t)o;
}
