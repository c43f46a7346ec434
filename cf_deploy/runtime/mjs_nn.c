/* mjs_nn.c: see mjs_nn.h. Written for the Cortex-M4F: float only, f literals. */
#include "mjs_nn.h"

#include <math.h>

void mjs_dense(const mjs_dense_t *layer, const float *x, float *y)
{
  const float *w = layer->weight;
  const int n = layer->in;
  for (int o = 0; o < layer->out; ++o) {
    /* four partial sums: fewer loop branches on the M4 and independent FMA chains */
    float a0 = layer->bias[o], a1 = 0.0f, a2 = 0.0f, a3 = 0.0f;
    int i = 0;
    for (; i + 4 <= n; i += 4, w += 4) {
      a0 += w[0] * x[i];
      a1 += w[1] * x[i + 1];
      a2 += w[2] * x[i + 2];
      a3 += w[3] * x[i + 3];
    }
    for (; i < n; ++i, ++w) {
      a0 += w[0] * x[i];
    }
    y[o] = (a0 + a1) + (a2 + a3);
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
  float *q = work, *k = work + t * e, *v = work + 2 * t * e, *ctx = work + 3 * t * e;
  const mjs_dense_t wq = {e, e, att->in_weight, att->in_bias};
  const mjs_dense_t wk = {e, e, att->in_weight + e * e, att->in_bias + e};
  const mjs_dense_t wv = {e, e, att->in_weight + 2 * e * e, att->in_bias + 2 * e};
  for (int i = 0; i < t; ++i) {
    mjs_dense(&wq, tokens + i * e, q + i * e);
    mjs_dense(&wk, tokens + i * e, k + i * e);
    mjs_dense(&wv, tokens + i * e, v + i * e);
  }
  for (int h = 0; h < att->heads; ++h) {
    const int off = h * head_dim;
    for (int i = 0; i < t; ++i) {
      float score[MJS_MAX_TOKENS];
      float top = -INFINITY, total = 0.0f;
      for (int j = 0; j < t; ++j) {
        float s = 0.0f;
        for (int d = 0; d < head_dim; ++d) s += q[i * e + off + d] * k[j * e + off + d];
        score[j] = s * scale;
        top = score[j] > top ? score[j] : top;
      }
      for (int j = 0; j < t; ++j) {
        score[j] = expf(score[j] - top);
        total += score[j];
      }
      for (int d = 0; d < head_dim; ++d) {
        float acc = 0.0f;
        for (int j = 0; j < t; ++j) acc += score[j] * v[j * e + off + d];
        ctx[i * e + off + d] = acc / total;
      }
    }
  }
  for (int i = 0; i < t; ++i) mjs_dense(&att->out, ctx + i * e, out + i * e);
}
