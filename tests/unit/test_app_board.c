/* The boards' FAULT_RECORD handler (firmware/boards/common/board_app.c) on the host, against
 * fakes of the fault and boot records: each refusal carries a message, so LAST_ERROR says why. */
#include <string.h>

#include "fxt.h"
/* the handler is static: the file is compiled into this test */
#include "board_app.c"

/* ------------------------------------------------------------------ fakes of cortexm.h */
static board_fault_t fake_fault;
uint32_t board_fault_get(board_fault_t *out)
{
    *out = fake_fault;
    return fake_fault.count;
}
void board_fault_clear(void) { memset(&fake_fault, 0, sizeof fake_fault); }
int board_fault_safe_mode(void) { return 0; }
void board_fault_streak_end(void) {}
uint32_t board_cycles(void) { return 0; }
void board_boot_get(board_boot_t *out) { memset(out, 0, sizeof *out); }
void board_boot_session_set(uint16_t session) { (void)session; }

static proto_err_t ask(uint16_t length, uint32_t flags, size_t cap, fxl_app_reply_t *reply,
                       uint8_t *out)
{
    proto_header_t h;
    uint8_t payload[4];
    memset(&h, 0, sizeof h);
    h.type = PROTO_FAULT_RECORD;
    h.length = length;
    proto_put32(payload, flags);
    memset(reply, 0, sizeof *reply);
    reply->payload = out;
    reply->cap = cap;
    return fault_request(NULL, NULL, &h, payload, reply);
}

static void test_refusals_say_why(void)
{
    uint8_t out[64];
    fxl_app_reply_t reply;
    fake_fault.count = 1;
    fake_fault.pc = 0x428;
    FXT_CHECK_EQ_I(ask(4, 0, sizeof out, &reply, out), PROTO_OK);
    FXT_CHECK_EQ_I(reply.len, 24);
    FXT_CHECK_EQ_I(proto_get32(out + 4), 0x428);
    /* a payload of another length */
    FXT_CHECK_EQ_I(ask(3, 0, sizeof out, &reply, out), PROTO_E_LENGTH);
    FXT_CHECK(reply.msg != NULL && strstr(reply.msg, "4 bytes") != NULL);
    FXT_CHECK_EQ_I(ask(5, 0, sizeof out, &reply, out), PROTO_E_LENGTH);
    FXT_CHECK(reply.msg != NULL && strstr(reply.msg, "4 bytes") != NULL);
    /* a reply over the payload's room: the short one in 24 bytes, the long one not */
    FXT_CHECK_EQ_I(ask(4, FAULT_FLAG_LONG, 24, &reply, out), PROTO_E_NO_MEMORY);
    FXT_CHECK(reply.msg != NULL && strstr(reply.msg, "32") != NULL);
    FXT_CHECK_EQ_I(ask(4, 0, 23, &reply, out), PROTO_E_NO_MEMORY);
    FXT_CHECK(reply.msg != NULL && strstr(reply.msg, "24") != NULL);
    FXT_CHECK_EQ_I(ask(4, 0, 24, &reply, out), PROTO_OK);
    /* flags: already said */
    FXT_CHECK_EQ_I(ask(4, 4, sizeof out, &reply, out), PROTO_E_ARG);
    FXT_CHECK(reply.msg != NULL);
    /* none of them cleared the record */
    FXT_CHECK_EQ_I(fake_fault.count, 1);
}

int main(void)
{
    FXT_RUN(test_refusals_say_why);
    return fxt_done("app_board");
}
