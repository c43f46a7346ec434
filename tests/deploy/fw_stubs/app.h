/* TEST STUB, not the firmware. */
#ifndef STUB_APP_H
#define STUB_APP_H
void appMain(void);
#endif
