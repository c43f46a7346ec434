/* TEST STUB, not the firmware: the app-channel receive call of app_channel.h. */
#ifndef STUB_APP_CHANNEL_H
#define STUB_APP_CHANNEL_H
#include <stddef.h>
#define APPCHANNEL_WAIT_FOREVER (-1)
#define APPCHANNEL_MTU (31)
size_t appchannelReceiveDataPacket(void *buffer, size_t length, int timeout_ms);
#endif
