/* mjs_app.c: see mjs_app.h. Lock-free single-writer publication of the inputs. */
#include "mjs_app.h"

#include <stdatomic.h>
#include <string.h>

typedef struct {
  int used;
  uint32_t stamp;
  mjs_neighbor_t state;
} slot_t;

static struct {
  volatile uint32_t seq;  /* odd while a setter writes */
  volatile uint32_t now;  /* last stabilizer tick */
  int has_goal;
  float goal[3];
  slot_t slots[MJS_MAX_NEIGHBOR_LIST];
  int num_cylinders;
  mjs_cylinder_t cylinders[MJS_MAX_OBSTACLE_LIST];
} g_in;

static void begin_write(void)
{
  g_in.seq = g_in.seq + 1u;
  atomic_signal_fence(memory_order_seq_cst);
}

static void end_write(void)
{
  atomic_signal_fence(memory_order_seq_cst);
  g_in.seq = g_in.seq + 1u;
}

int mjsAppSetNeighbor(uint8_t id, const float position[3], const float velocity[3])
{
  if (id >= MJS_MAX_NEIGHBOR_LIST) return -1;
  begin_write();
  slot_t *s = &g_in.slots[id];
  memcpy(s->state.position, position, sizeof(s->state.position));
  memcpy(s->state.velocity, velocity, sizeof(s->state.velocity));
  s->stamp = g_in.now;
  s->used = 1;
  end_write();
  return 0;
}

int mjsAppRemoveNeighbor(uint8_t id)
{
  if (id >= MJS_MAX_NEIGHBOR_LIST) return -1;
  begin_write();
  g_in.slots[id].used = 0;
  end_write();
  return 0;
}

int mjsAppSetObstacle(uint8_t index, uint8_t count, float x, float y, float radius)
{
  if (index >= MJS_MAX_OBSTACLE_LIST || count > MJS_MAX_OBSTACLE_LIST) return -1;
  begin_write();
  g_in.cylinders[index].x = x;
  g_in.cylinders[index].y = y;
  g_in.cylinders[index].radius = radius;
  g_in.num_cylinders = count;
  end_write();
  return 0;
}

void mjsAppSetGoal(const float goal[3])
{
  begin_write();
  memcpy(g_in.goal, goal, sizeof(g_in.goal));
  g_in.has_goal = 1;
  end_write();
}

static float read_f32(const uint8_t *p)
{
  float v;
  memcpy(&v, p, sizeof(v));
  return v;
}

int mjsAppHandlePacket(const uint8_t *data, size_t length)
{
  float f[6];
  if (length < 1) return -1;
  switch (data[0]) {
  case 0x01:
    if (length != 26) return -1;
    for (int i = 0; i < 6; ++i) f[i] = read_f32(data + 2 + 4 * i);
    return mjsAppSetNeighbor(data[1], f, f + 3);
  case 0x02:
    if (length != 2) return -1;
    return mjsAppRemoveNeighbor(data[1]);
  case 0x03:
    if (length != 15) return -1;
    return mjsAppSetObstacle(data[1], data[2], read_f32(data + 3), read_f32(data + 7),
                             read_f32(data + 11));
  case 0x04:
    if (length != 13) return -1;
    for (int i = 0; i < 3; ++i) f[i] = read_f32(data + 1 + 4 * i);
    mjsAppSetGoal(f);
    return 0;
  default:
    return -1;
  }
}

void mjsAppTick(uint32_t tick)
{
  g_in.now = tick;
}

int mjsAppSnapshot(mjs_world_t *world, uint32_t tick)
{
  /* The controller runs in the stabilizer task, above every setter's priority on this
   * single core: a setter never runs during this copy, so an even counter at the start
   * means the data is consistent; odd means a setter was preempted mid-write. */
  const uint32_t seq = g_in.seq;
  if (seq & 1u) return 0;
  atomic_signal_fence(memory_order_seq_cst);
  world->has_goal = g_in.has_goal;
  memcpy(world->goal, g_in.goal, sizeof(world->goal));
  world->num_neighbors = 0;
  for (int i = 0; i < MJS_MAX_NEIGHBOR_LIST; ++i) {
    const slot_t *s = &g_in.slots[i];
    if (s->used && (uint32_t)(tick - s->stamp) <= MJS_NEIGHBOR_TIMEOUT_TICKS) {
      world->neighbors[world->num_neighbors++] = s->state;
    }
  }
  world->num_cylinders = g_in.num_cylinders;
  memcpy(world->cylinders, g_in.cylinders, sizeof(world->cylinders));
  return 1;
}
