/*
 * mjs_obs.h: the on-board observation builder, the same math and order as
 * mjswarm_env.observations (see mjswarm_env/layout.py for the vector):
 *
 *   own (19)        position - goal (3, world, m), velocity (3, world, m/s),
 *                   rotation body->world row-major (9), angular velocity (3, body, rad/s),
 *                   altitude z (1, m)
 *   neighbours (6K) the K nearest others by centre distance (ties: lower list index),
 *                   nearest first, each (neighbour - self) position (3, clipped per axis
 *                   to +-rel_pos_clip m) then velocity (3, +-rel_vel_clip m/s); missing
 *                   slots are zeros
 *   obstacles (9)   signed distance (m) from the 3 x 3 grid points around the drone
 *                   (spacing sdf_spacing, flat index 3 * ix + iy, x outer) to the nearest
 *                   cylinder surface (axis distance - radius), min(., sdf_clip)
 *
 * Frames are the firmware's: world z up, body x forward / y left / z up (FLU).
 */
#ifndef MJS_OBS_H
#define MJS_OBS_H

#define MJS_OWN_SIZE 19
#define MJS_NEIGHBOR_SIZE 6
#define MJS_SDF_SIZE 9

/* Where the blocks sit in the flat observation and the env's clipping constants. */
typedef struct {
  int num_neighbors;    /* K */
  int own_offset;       /* start of the 19 own-state values */
  int neighbor_offset;  /* start of the 6K neighbour values */
  int obstacle_offset;  /* start of the 9 SDF values */
  float rel_pos_clip;   /* m */
  float rel_vel_clip;   /* m/s */
  float sdf_spacing;    /* m */
  float sdf_clip;       /* m */
} mjs_obs_layout_t;

/* The drone's own estimate, as the firmware gives it. */
typedef struct {
  float position[3];   /* m, world */
  float velocity[3];   /* m/s, world */
  float quat_xyzw[4];  /* body->world unit quaternion, (x, y, z, w) like state_t */
  float gyro_dps[3];   /* deg/s, body, like sensorData_t.gyro */
  float goal[3];       /* m, world */
} mjs_own_input_t;

typedef struct {
  float position[3];   /* m, world */
  float velocity[3];   /* m/s, world */
} mjs_neighbor_t;

/* A vertical floor-to-ceiling cylinder. */
typedef struct {
  float x, y;          /* m, world, axis */
  float radius;        /* m */
} mjs_cylinder_t;

/* Rotation matrix body->world R[9] (row-major) of a unit quaternion (x, y, z, w). */
void mjs_quat_to_rotmat(const float quat_xyzw[4], float r[9]);

/* Own-state block out[19]. */
void mjs_own_state(const mjs_own_input_t *own, float out[MJS_OWN_SIZE]);

/* Neighbour block out[6K] from `count` neighbours (any order, self excluded). */
void mjs_neighbor_block(const mjs_obs_layout_t *layout, const float self_position[3],
                        const float self_velocity[3], const mjs_neighbor_t *neighbors,
                        int count, float *out);

/* SDF block out[9] from `count` cylinders (count 0: every value is sdf_clip). */
void mjs_sdf_block(const mjs_obs_layout_t *layout, const float self_position[3],
                   const mjs_cylinder_t *cylinders, int count, float out[MJS_SDF_SIZE]);

/* The whole observation into obs (the layout's blocks; other entries untouched). */
void mjs_build_observation(const mjs_obs_layout_t *layout, const mjs_own_input_t *own,
                           const mjs_neighbor_t *neighbors, int num_neighbors,
                           const mjs_cylinder_t *cylinders, int num_cylinders, float *obs);

#endif /* MJS_OBS_H */
