/* TEST STUB, not the firmware: DEBUG_PRINT goes to stub_debug_print (harness). */
#ifndef STUB_DEBUG_H
#define STUB_DEBUG_H
void stub_debug_print(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
#define DEBUG_PRINT(...) stub_debug_print(__VA_ARGS__)
#endif
