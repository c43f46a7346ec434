/*
 * mjs_app.h: how the world reaches the mjswarm controller on the drone.
 *
 * The controller needs, besides its own state estimate:
 *   - the goal (m, world): the commander's position setpoint when x, y and z are
 *     modeAbs (cflib send_position_setpoint, the high-level commander's go_to), else the
 *     last mjsAppSetGoal; with neither, the controller outputs zero forces;
 *   - the other drones' positions (m) and velocities (m/s), world frame, by drone id;
 *     an entry not refreshed for MJS_NEIGHBOR_TIMEOUT_TICKS stabilizer ticks (ms) is
 *     ignored;
 *   - the cylinders (axis x, y and radius, m): up to MJS_MAX_OBSTACLE_LIST.
 *
 * The setters may be called from any one task (the app task; e.g. fed by the app channel
 * decoder mjsAppHandlePacket below, or by a P2P callback) while the stabilizer runs the
 * controller: writes are published with a sequence counter and the controller keeps its
 * previous copy while a write is in progress (it assumes, as in the firmware, that the
 * stabilizer task outranks the setters' task). They never block.
 *
 * App-channel packets (little-endian floats, at most 31 bytes):
 *   0x01 id:u8 px py pz vx vy vz:f32    set neighbour `id` (26 bytes)
 *   0x02 id:u8                          forget neighbour `id`
 *   0x03 index:u8 count:u8 x y r:f32    set cylinder `index`, obstacle count `count` (15 bytes)
 *   0x04 gx gy gz:f32                   set the goal (13 bytes)
 */
#ifndef MJS_APP_H
#define MJS_APP_H

#include <stddef.h>
#include <stdint.h>

#include "mjs_obs.h"
#include "mjs_policy_config.h"

#define MJS_NEIGHBOR_TIMEOUT_TICKS 500u

/* A consistent copy of the inputs, as the controller sees them. */
typedef struct {
  int has_goal;
  float goal[3];
  int num_neighbors;
  mjs_neighbor_t neighbors[MJS_MAX_NEIGHBOR_LIST];
  int num_cylinders;
  mjs_cylinder_t cylinders[MJS_MAX_OBSTACLE_LIST];
} mjs_world_t;

/* Returns 0, or -1 when id >= MJS_MAX_NEIGHBOR_LIST. */
int mjsAppSetNeighbor(uint8_t id, const float position[3], const float velocity[3]);
int mjsAppRemoveNeighbor(uint8_t id);
/* Returns 0, or -1 when index or count exceed MJS_MAX_OBSTACLE_LIST. */
int mjsAppSetObstacle(uint8_t index, uint8_t count, float x, float y, float radius);
void mjsAppSetGoal(const float goal[3]);
/* Decodes one app-channel packet (format above); returns 0, or -1 if malformed. */
int mjsAppHandlePacket(const uint8_t *data, size_t length);

/* For the controller: copy the latest inputs into *world, keeping only neighbours
 * refreshed within the timeout of `tick`. Returns 1 if updated, 0 if a write was in
 * progress (world keeps its previous content). */
int mjsAppSnapshot(mjs_world_t *world, uint32_t tick);
/* The controller reports the stabilizer tick here; setters stamp entries with it. */
void mjsAppTick(uint32_t tick);

#endif /* MJS_APP_H */
