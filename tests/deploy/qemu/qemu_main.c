/* qemu test image: the golden pair of the generated app, and SysTick around one inference
 * (observation building + network) under -icount. Prints key=value lines. */
#include <stdint.h>

#include "mjs_policy_data.h"

void semihost_write(const char *s);

#define SYST_CSR (*(volatile uint32_t *)0xE000E010u)
#define SYST_RVR (*(volatile uint32_t *)0xE000E014u)
#define SYST_CVR (*(volatile uint32_t *)0xE000E018u)

static void put_u32(const char *key, uint32_t v)
{
  char buf[48];
  int n = 0;
  while (key[n] && n < 30) { buf[n] = key[n]; ++n; }
  buf[n++] = '=';
  char digits[11];
  int d = 0;
  do { digits[d++] = (char)('0' + v % 10u); v /= 10u; } while (v);
  while (d) buf[n++] = digits[--d];
  buf[n++] = '\n';
  buf[n] = 0;
  semihost_write(buf);
}

static uint32_t bits(float f)
{
  union { float f; uint32_t u; } x = {f};
  return x.u;
}

static float g_obs[MJS_OBS_DIM], g_action[4], g_forces[4], g_work[MJS_POLICY_WORK];

static void infer(void)
{
  mjs_build_observation(&mjs_obs_layout, &mjs_golden_own, mjs_golden_neighbors,
                        MJS_GOLDEN_NUM_NEIGHBORS, mjs_golden_cylinders,
                        MJS_GOLDEN_NUM_CYLINDERS, g_obs);
  (void)mjs_policy_forward(&mjs_policy, g_obs, g_work, g_action);
  mjs_action_to_forces(g_action, 4, g_forces);
}

static void observe_only(void)
{
  mjs_build_observation(&mjs_obs_layout, &mjs_golden_own, mjs_golden_neighbors,
                        MJS_GOLDEN_NUM_NEIGHBORS, mjs_golden_cylinders,
                        MJS_GOLDEN_NUM_CYLINDERS, g_obs);
}

static void network_only(void)
{
  (void)mjs_policy_forward(&mjs_policy, g_obs, g_work, g_action);
}

static void nothing(void)
{
}

/* SysTick ticks (down-counter, processor clock) spent in fn. */
static uint32_t ticks(void (*fn)(void))
{
  SYST_CSR = 0;
  SYST_RVR = 0x00FFFFFFu;
  SYST_CVR = 0;
  SYST_CSR = 5u; /* enable, processor clock, no interrupt */
  const uint32_t t0 = SYST_CVR;
  fn();
  const uint32_t t1 = SYST_CVR;
  return (t0 - t1) & 0x00FFFFFFu;
}

/* exactly 2 * 4096 + 1 instructions: a known length to calibrate ticks per instruction */
static void known(void)
{
  __asm volatile(
      "movw r3, #4096\n"
      "1: subs r3, r3, #1\n"
      "bne 1b\n"
      ::: "r3", "cc");
}

int main(void)
{
  semihost_write("checkpoint=" MJS_CHECKPOINT_NAME "\n");
  infer();
  int ok = 1;
  float e_obs = 0.0f, e_act = 0.0f;
  for (int i = 0; i < MJS_OBS_DIM; ++i) {
    const float d = g_obs[i] > mjs_golden_obs[i] ? g_obs[i] - mjs_golden_obs[i]
                                                 : mjs_golden_obs[i] - g_obs[i];
    e_obs = d > e_obs ? d : e_obs;
  }
  for (int i = 0; i < 4; ++i) {
    const float d = g_action[i] > mjs_golden_action[i] ? g_action[i] - mjs_golden_action[i]
                                                       : mjs_golden_action[i] - g_action[i];
    e_act = d > e_act ? d : e_act;
    put_u32("force_bits", bits(g_forces[i]));
  }
  ok = e_obs <= MJS_GOLDEN_TOLERANCE && e_act <= MJS_GOLDEN_TOLERANCE;
  put_u32("obs_err_bits", bits(e_obs));
  put_u32("action_err_bits", bits(e_act));
  put_u32("ticks_empty", ticks(nothing));
  put_u32("ticks_known", ticks(known));
  put_u32("ticks_infer", ticks(infer));
  put_u32("ticks_observe", ticks(observe_only));
  put_u32("ticks_network", ticks(network_only));
  semihost_write(ok ? "golden=PASS\n" : "golden=FAIL\n");
  return ok ? 0 : 1;
}
