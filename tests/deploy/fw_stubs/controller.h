/* TEST STUB, not the firmware: the out-of-tree controller declarations of controller.h. */
#ifndef STUB_CONTROLLER_H
#define STUB_CONTROLLER_H
#include "stabilizer_types.h"
void controllerOutOfTreeInit(void);
bool controllerOutOfTreeTest(void);
void controllerOutOfTree(control_t *control, const setpoint_t *setpoint,
                         const sensorData_t *sensors, const state_t *state,
                         const uint32_t tick);
#endif
