// PPE matrix A = -<lap> (eq. 5) over fluid + wall unknowns, assembled as CSR on the GPU.
// Launchers: solver/cuda/backend_cupy.py (class Kernels).  Definition: Backend.ppe_matrix in solver/protocol.py.
//
// Row t (fluid t < Nf, wall Nf + w): kept rows hold A_tt = c sum_k W_l(r_tk) over all PPE neighbours
// (fluid, wall; the static wall-wall part from ww_off/ww_idx/ww_w) first, then A_tk = -c W_l(r_tk)
// for neighbours k that are kept and have W_l > 0; rows not kept are identity rows.
// Pass 1 (ppe_count) writes the row lengths, pass 2 (ppe_fill) the entries at the scanned offsets.
#include "mps_common.cuh"

#define PPE_ARGS const real* __restrict__ pos, const real* __restrict__ bpos, const int* __restrict__ ff_off, \
    const int* __restrict__ ff_idx, const int* __restrict__ fb_off, const int* __restrict__ fb_idx,           \
    const int* __restrict__ wf_off, const int* __restrict__ wf_idx, const int* __restrict__ ww_off,           \
    const int* __restrict__ ww_idx, const real* __restrict__ ww_w, const unsigned char* __restrict__ keep,     \
    const int nf, const int nw, const real rmax2, const real re_l, const real c

// Visit the PPE neighbours of row t: body(col, W) for each (W may be 0 beyond re_l).
template <typename F>
__device__ __forceinline__ void ppe_row_neighbours(PPE_ARGS, const int t, F body) {
    if (t < nf) {
        const real* pi = pos + (long long)t * DIM;
        for (int q = ff_off[t], e = ff_off[t + 1]; q < e; ++q) {
            const int j = ff_idx[q];
            real d[DIM];
            const real r2 = diff_r2(pi, pos + (long long)j * DIM, d);
            if (r2 < rmax2) body(j, weight(sqrt(r2), re_l));
        }
        for (int q = fb_off[t], e = fb_off[t + 1]; q < e; ++q) {
            const int b = fb_idx[q];
            if (b >= nw) continue;
            real d[DIM];
            const real r2 = diff_r2(pi, bpos + (long long)b * DIM, d);
            if (r2 < rmax2) body(nf + b, weight(sqrt(r2), re_l));
        }
    } else {
        const int w = t - nf;
        const real* pw = bpos + (long long)w * DIM;
        for (int q = wf_off[w], e = wf_off[w + 1]; q < e; ++q) {
            const int i = wf_idx[q];
            real d[DIM];
            const real r2 = diff_r2(pos + (long long)i * DIM, pw, d);
            if (r2 < rmax2) body(i, weight(sqrt(r2), re_l));
        }
        for (int q = ww_off[w], e = ww_off[w + 1]; q < e; ++q) body(nf + ww_idx[q], ww_w[q]);
    }
}

extern "C" __global__ void ppe_count(PPE_ARGS, int* __restrict__ row_len) {
    const int t = blockIdx.x * blockDim.x + threadIdx.x;
    if (t >= nf + nw) return;
    int n = 1;
    if (keep[t]) {
        ppe_row_neighbours(pos, bpos, ff_off, ff_idx, fb_off, fb_idx, wf_off, wf_idx, ww_off, ww_idx, ww_w, keep,
                           nf, nw, rmax2, re_l, c, t, [&](int k, real w) {
                               if (w > 0 && keep[k]) ++n;
                           });
    }
    row_len[t] = n;
}

extern "C" __global__ void ppe_fill(PPE_ARGS, const int* __restrict__ row_ptr, int* __restrict__ col,
                                    cgreal* __restrict__ val, cgreal* __restrict__ diag) {
    const int t = blockIdx.x * blockDim.x + threadIdx.x;
    if (t >= nf + nw) return;
    const int p0 = row_ptr[t];
    col[p0] = t;
    if (!keep[t]) {
        val[p0] = (cgreal)1.0;
        diag[t] = (cgreal)1.0;
        return;
    }
    int p = p0 + 1;
    real sum = 0;
    ppe_row_neighbours(pos, bpos, ff_off, ff_idx, fb_off, fb_idx, wf_off, wf_idx, ww_off, ww_idx, ww_w, keep,
                       nf, nw, rmax2, re_l, c, t, [&](int k, real w) {
                           sum += w;
                           if (w > 0 && keep[k]) {
                               col[p] = k;
                               val[p] = (cgreal)(-(c * w));
                               ++p;
                           }
                       });
    const cgreal dg = (cgreal)(c * sum);
    val[p0] = dg;
    diag[t] = dg;
}
