/* mjs_nn.c: see mjs_nn.h. Written for the Cortex-M4F: float only, f literals. */
#include "mjs_nn.h"

#include <math.h>

void mjs_dense(const mjs_dense_t *layer, const float *x, float *y)
{
  /* Four output rows per pass: each input is loaded once for four rows and the per-row
   * set-up is paid a quarter as often (the layers here are 4 to 16 wide); the four
   * accumulators are independent multiply-add chains on the Cortex-M4's FPU. */
  const int n = layer->in, out = layer->out;
  const float *w = layer->weight;
  int o = 0;
  for (; o + 4 <= out; o += 4) {
    const float *w0 = w + o * n, *w1 = w0 + n, *w2 = w1 + n, *w3 = w2 + n;
    float a0 = layer->bias[o], a1 = layer->bias[o + 1];
    float a2 = layer->bias[o + 2], a3 = layer->bias[o + 3];
    for (int i = 0; i < n; ++i) {
      const float xi = x[i];
      a0 += w0[i] * xi;
      a1 += w1[i] * xi;
      a2 += w2[i] * xi;
      a3 += w3[i] * xi;
    }
    y[o] = a0;
    y[o + 1] = a1;
    y[o + 2] = a2;
    y[o + 3] = a3;
  }
  for (; o < out; ++o) {
    const float *w0 = w + o * n;
    float a0 = layer->bias[o];
    for (int i = 0; i < n; ++i) a0 += w0[i] * x[i];
    y[o] = a0;
  }
}

/* tanh as x P(x^2) / Q(x^2), degree 4 over 4, fitted (Sanathanan-Koerner least squares)
 * on [0, 9]; beyond 9 tanh is 1 to float precision. Max abs error 3.3e-7 in float, ten
 * multiply-adds and one division: about a tenth of newlib's tanhf on the Cortex-M4, where
 * the network's tanh calls were most of its instructions. */
static float mjs_tanh(float x)
{
  if (x > 9.0f) return 1.0f;
  if (x < -9.0f) return -1.0f;
  const float s = x * x;
  const float p = 1.0f + s * (0.133924276f + s * (0.0035091287f + s * (2.08318615e-05f
                  + s * 1.36632989e-08f)));
  const float q = 1.0f + s * (0.46725747f + s * (0.0259284992f + s * (0.000330777693f
                  + s * 7.90288937e-07f)));
  const float y = x * p / q;
  return y > 1.0f ? 1.0f : (y < -1.0f ? -1.0f : y);
}

int mjs_activate(int activation, float *x, int n)
{
  int i;
  switch (activation) {
  case MJS_ACT_NONE:
    return 0;
  case MJS_ACT_TANH:
    for (i = 0; i < n; ++i) x[i] = mjs_tanh(x[i]);
    return 0;
  case MJS_ACT_RELU:
    for (i = 0; i < n; ++i) x[i] = x[i] > 0.0f ? x[i] : 0.0f;
    return 0;
  case MJS_ACT_ELU:
    for (i = 0; i < n; ++i) x[i] = x[i] > 0.0f ? x[i] : expm1f(x[i]);
    return 0;
  case MJS_ACT_GELU:
    for (i = 0; i < n; ++i) x[i] = 0.5f * x[i] * (1.0f + erff(x[i] * 0.707106781f));
    return 0;
  case MJS_ACT_SILU:
    for (i = 0; i < n; ++i) x[i] = x[i] / (1.0f + expf(-x[i]));
    return 0;
  default:
    return -1;
  }
}

void mjs_mlp(const mjs_mlp_t *mlp, const float *x, int in_width, float *out, float *scratch)
{
  const int n = mlp->num_layers;
  if (n == 0) {
    for (int i = 0; i < in_width; ++i) out[i] = x[i];
    return;
  }
  const float *src = x;
  for (int l = 0; l < n; ++l) {
    /* alternate so that the last layer lands in `out` */
    float *dst = ((n - 1 - l) % 2 == 0) ? out : scratch;
    mjs_dense(&mlp->layers[l], src, dst);
    (void)mjs_activate(mlp->activation, dst, mlp->layers[l].out);
    src = dst;
  }
}

void mjs_layer_norm(float *x, int n, const float *weight, const float *bias, float eps)
{
  float mean = 0.0f, var = 0.0f;
  for (int i = 0; i < n; ++i) mean += x[i];
  mean /= (float)n;
  for (int i = 0; i < n; ++i) {
    const float d = x[i] - mean;
    var += d * d;
  }
  var /= (float)n;
  const float inv = 1.0f / sqrtf(var + eps);
  for (int i = 0; i < n; ++i) x[i] = (x[i] - mean) * inv * weight[i] + bias[i];
}

void mjs_attention(const mjs_attention_t *att, const float *tokens, int num_tokens,
                   float *out, float *work)
{
  const int e = att->embed, t = num_tokens;
  const int head_dim = e / att->heads;
  const float scale = 1.0f / sqrtf((float)head_dim);
  /* One [3e x e] projection per token (torch's packed in_proj): row i of qkv holds
   * q_i (e), k_i (e), v_i (e); the stride between tokens is 3e. */
  float *qkv = work, *ctx = work + 3 * t * e;
  const float *q = qkv, *k = qkv + e, *v = qkv + 2 * e;
  const mjs_dense_t in_proj = {e, 3 * e, att->in_weight, att->in_bias};
  for (int i = 0; i < t; ++i) mjs_dense(&in_proj, tokens + i * e, qkv + i * 3 * e);
  for (int h = 0; h < att->heads; ++h) {
    const int off = h * head_dim;
    for (int i = 0; i < t; ++i) {
      float score[MJS_MAX_TOKENS];
      float top = -INFINITY, total = 0.0f;
      for (int j = 0; j < t; ++j) {
        float s = 0.0f;
        for (int d = 0; d < head_dim; ++d) s += q[i * 3 * e + off + d] * k[j * 3 * e + off + d];
        score[j] = s * scale;
        top = score[j] > top ? score[j] : top;
      }
      for (int j = 0; j < t; ++j) {
        score[j] = expf(score[j] - top);
        total += score[j];
      }
      for (int d = 0; d < head_dim; ++d) {
        float acc = 0.0f;
        for (int j = 0; j < t; ++j) acc += score[j] * v[j * 3 * e + off + d];
        ctx[i * e + off + d] = acc / total;
      }
    }
  }
  for (int i = 0; i < t; ++i) mjs_dense(&att->out, ctx + i * e, out + i * e);
}
