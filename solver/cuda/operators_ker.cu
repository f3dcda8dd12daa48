// Gather-style particle operators: one thread per particle (row), looping over its candidate lists.
// Launchers: solver/cuda/backend_cupy.py (class Kernels).  Definitions: solver/backend_numpy.py.
//
// Candidate lists (CSR, rebuilt by neighbours_ker.cu when the skin is used up):
//   ff_off/ff_idx  fluid i -> fluid j (both directions)
//   fb_off/fb_idx  fluid i -> boundary b (0..Nw+Nd-1; b < Nw wall, else dummy)
//   wf_off/wf_idx  wall w  -> fluid i
// Pairs count where |r_ij|^2 < r_max^2 at the current positions (as NumpyBackend's pair lists).
// Rows: threads [0, Nf) are fluid particles, [Nf, Nf + Nw) wall particles.
#include "mps_common.cuh"

#define LISTS const int* __restrict__ ff_off, const int* __restrict__ ff_idx, const int* __restrict__ fb_off, \
              const int* __restrict__ fb_idx

// number density n* (fluid + wall rows), |F| of eq. 8 (fluid rows), fluid-wall contact (wall rows)
extern "C" __global__ void density_rows(const real* __restrict__ pos, const real* __restrict__ bpos, LISTS,
                                        const int* __restrict__ wf_off, const int* __restrict__ wf_idx,
                                        const int nf, const int nw, const real rmax2, const real re_n,
                                        const real re_l, const real f_coef, const real* __restrict__ wall_static,
                                        real* __restrict__ n_out, real* __restrict__ fnorm_out,
                                        unsigned char* __restrict__ contact_out) {
    const int t = blockIdx.x * blockDim.x + threadIdx.x;
    if (t < nf) {
        const real* pi = pos + (long long)t * DIM;
        real n = 0, f[DIM];
#pragma unroll
        for (int k = 0; k < DIM; ++k) f[k] = 0;
        for (int q = ff_off[t], e = ff_off[t + 1]; q < e; ++q) {
            real d[DIM];
            const real r2 = diff_r2(pi, pos + (long long)ff_idx[q] * DIM, d);
            if (r2 < rmax2) {
                const real r = sqrt(r2), w = weight(r, re_n), s = w / max_tiny(r);
                n += w;
#pragma unroll
                for (int k = 0; k < DIM; ++k) f[k] -= d[k] * s;
            }
        }
        for (int q = fb_off[t], e = fb_off[t + 1]; q < e; ++q) {
            real d[DIM];
            const real r2 = diff_r2(pi, bpos + (long long)fb_idx[q] * DIM, d);
            if (r2 < rmax2) {
                const real r = sqrt(r2), w = weight(r, re_n), s = w / max_tiny(r);
                n += w;
#pragma unroll
                for (int k = 0; k < DIM; ++k) f[k] -= d[k] * s;
            }
        }
        n_out[t] = n;
        real f2 = 0;
#pragma unroll
        for (int k = 0; k < DIM; ++k) f2 += (f_coef * f[k]) * (f_coef * f[k]);
        fnorm_out[t] = sqrt(f2);
    } else if (t < nf + nw) {
        const int w = t - nf;
        const real* pw = bpos + (long long)w * DIM;
        real n = 0;
        unsigned char contact = 0;
        for (int q = wf_off[w], e = wf_off[w + 1]; q < e; ++q) {
            real d[DIM];
            const real r2 = diff_r2(pos + (long long)wf_idx[q] * DIM, pw, d);
            if (r2 < rmax2) {
                const real r = sqrt(r2);
                n += weight(r, re_n);
                if (weight(r, re_l) > 0) contact = 1;
            }
        }
        n_out[t] = wall_static[w] + n;
        contact_out[w] = contact;
    }
}

// acc_i = coef sum_j (u_j - u_i) W_l + coef sum_b (0 - u_i) W_l  (coef = nu 2D/(n0 lambda0));
// wall_out (DIM doubles, zeroed) += -sum_i coef sum_b (0 - u_i) W_l
extern "C" __global__ void viscous(const real* __restrict__ pos, const real* __restrict__ vel,
                                   const real* __restrict__ bpos, LISTS, const int nf, const real rmax2,
                                   const real re_l, const real coef, real* __restrict__ acc_out,
                                   double* __restrict__ wall_out) {
    const int i = blockIdx.x * blockDim.x + threadIdx.x;
    double wb[DIM];
#pragma unroll
    for (int k = 0; k < DIM; ++k) wb[k] = 0.0;
    if (i < nf) {
        const real* pi = pos + (long long)i * DIM;
        real ui[DIM], a[DIM], ab[DIM];
#pragma unroll
        for (int k = 0; k < DIM; ++k) { ui[k] = vel[(long long)i * DIM + k]; a[k] = 0; ab[k] = 0; }
        for (int q = ff_off[i], e = ff_off[i + 1]; q < e; ++q) {
            const int j = ff_idx[q];
            real d[DIM];
            const real r2 = diff_r2(pi, pos + (long long)j * DIM, d);
            if (r2 < rmax2) {
                const real w = weight(sqrt(r2), re_l);
#pragma unroll
                for (int k = 0; k < DIM; ++k) a[k] += (vel[(long long)j * DIM + k] - ui[k]) * w;
            }
        }
        for (int q = fb_off[i], e = fb_off[i + 1]; q < e; ++q) {
            real d[DIM];
            const real r2 = diff_r2(pi, bpos + (long long)fb_idx[q] * DIM, d);
            if (r2 < rmax2) {
                const real w = weight(sqrt(r2), re_l);
#pragma unroll
                for (int k = 0; k < DIM; ++k) ab[k] += (-ui[k]) * w;
            }
        }
#pragma unroll
        for (int k = 0; k < DIM; ++k) {
            acc_out[(long long)i * DIM + k] = coef * a[k] + coef * ab[k];
            wb[k] = -(double)(coef * ab[k]);
        }
    }
#pragma unroll
    for (int k = 0; k < DIM; ++k) block_atomic_add(wall_out + k, wb[k]);
}

// <div u> of fluid and wall rows: coef (u_j - u_i).(r_j - r_i) / r^2 W_g (coef = D/n0); dummies excluded
extern "C" __global__ void divergence_rows(const real* __restrict__ pos, const real* __restrict__ vel,
                                           const real* __restrict__ bpos, LISTS, const int* __restrict__ wf_off,
                                           const int* __restrict__ wf_idx, const int nf, const int nw,
                                           const real rmax2, const real re_g, const real coef,
                                           real* __restrict__ out) {
    const int t = blockIdx.x * blockDim.x + threadIdx.x;
    if (t < nf) {
        const real* pi = pos + (long long)t * DIM;
        real ui[DIM];
#pragma unroll
        for (int k = 0; k < DIM; ++k) ui[k] = vel[(long long)t * DIM + k];
        real s = 0;
        for (int q = ff_off[t], e = ff_off[t + 1]; q < e; ++q) {
            const int j = ff_idx[q];
            real d[DIM];
            const real r2 = diff_r2(pi, pos + (long long)j * DIM, d);
            if (r2 < rmax2) {
                const real r = sqrt(r2);
                real dot = 0;
#pragma unroll
                for (int k = 0; k < DIM; ++k) dot += (vel[(long long)j * DIM + k] - ui[k]) * d[k];
                s += coef * dot / max_tiny(r * r) * weight(r, re_g);
            }
        }
        for (int q = fb_off[t], e = fb_off[t + 1]; q < e; ++q) {
            const int b = fb_idx[q];
            if (b >= nw) continue;   // dummy particles carry no PPE unknown
            real d[DIM];
            const real r2 = diff_r2(pi, bpos + (long long)b * DIM, d);
            if (r2 < rmax2) {
                const real r = sqrt(r2);
                real dot = 0;
#pragma unroll
                for (int k = 0; k < DIM; ++k) dot += (-ui[k]) * d[k];
                s += coef * dot / max_tiny(r * r) * weight(r, re_g);
            }
        }
        out[t] = s;
    } else if (t < nf + nw) {
        const int w = t - nf;
        const real* pw = bpos + (long long)w * DIM;
        real s = 0;
        for (int q = wf_off[w], e = wf_off[w + 1]; q < e; ++q) {
            const int i = wf_idx[q];
            real d[DIM];
            const real r2 = diff_r2(pos + (long long)i * DIM, pw, d);
            if (r2 < rmax2) {
                const real r = sqrt(r2);
                real dot = 0;
#pragma unroll
                for (int k = 0; k < DIM; ++k) dot += (-vel[(long long)i * DIM + k]) * d[k];
                s += coef * dot / max_tiny(r * r) * weight(r, re_g);
            }
        }
        out[t] = s;
    }
}

// <grad P>_i over fluid, wall and dummy neighbours (solver.gradients):
//   model 0 (symmetric, eq. 4):        sum_j coef (P_i + P_j) / r^2 (r_j - r_i) W_g
//   model 1 (min_pressure, K&O 1996):  sum_j coef (P_j - P^_i) / r^2 (r_j - r_i) W_g,
//                                      P^_i = min(P_i, P_j over the neighbours with W_g > 0)
// wall_out (DIM doubles, zeroed) += the eq. 4 fluid-boundary terms coef (P_i + P_b) / r^2 (r_b - r_i) W_g
// summed, in either model (the liquid's pressure force on the tank, NumpyBackend.pressure_gradient)
__device__ __forceinline__ real boundary_pressure(const real* __restrict__ p_fw, const real* __restrict__ p_dummy,
                                                  const int nf, const int nw, const int b) {
    return b < nw ? p_fw[nf + b] : p_dummy[b - nw];
}

extern "C" __global__ void pressure_gradient(const real* __restrict__ pos, const real* __restrict__ p_fw,
                                             const real* __restrict__ p_dummy, const real* __restrict__ bpos,
                                             LISTS, const int nf, const int nw, const real rmax2,
                                             const real re_g, const real coef, const int model,
                                             real* __restrict__ grad_out, double* __restrict__ wall_out) {
    const int i = blockIdx.x * blockDim.x + threadIdx.x;
    double wb[DIM];
#pragma unroll
    for (int k = 0; k < DIM; ++k) wb[k] = 0.0;
    if (i < nf) {
        const real* pi = pos + (long long)i * DIM;
        const real P = p_fw[i];
        real pmin = P;
        if (model == 1) {
            for (int q = ff_off[i], e = ff_off[i + 1]; q < e; ++q) {
                const int j = ff_idx[q];
                real d[DIM];
                const real r2 = diff_r2(pi, pos + (long long)j * DIM, d);
                if (r2 < rmax2 && weight(sqrt(r2), re_g) > 0) pmin = fmin(pmin, p_fw[j]);
            }
            for (int q = fb_off[i], e = fb_off[i + 1]; q < e; ++q) {
                const int b = fb_idx[q];
                real d[DIM];
                const real r2 = diff_r2(pi, bpos + (long long)b * DIM, d);
                if (r2 < rmax2 && weight(sqrt(r2), re_g) > 0) pmin = fmin(pmin, boundary_pressure(p_fw, p_dummy, nf, nw, b));
            }
        }
        real g[DIM], gb[DIM], ws[DIM];
#pragma unroll
        for (int k = 0; k < DIM; ++k) { g[k] = 0; gb[k] = 0; ws[k] = 0; }
        for (int q = ff_off[i], e = ff_off[i + 1]; q < e; ++q) {
            const int j = ff_idx[q];
            real d[DIM];
            const real r2 = diff_r2(pi, pos + (long long)j * DIM, d);
            if (r2 < rmax2) {
                const real r = sqrt(r2);
                const real ps = model == 1 ? p_fw[j] - pmin : P + p_fw[j];
                const real s = coef * ps / max_tiny(r * r) * weight(r, re_g);
#pragma unroll
                for (int k = 0; k < DIM; ++k) g[k] += d[k] * s;
            }
        }
        for (int q = fb_off[i], e = fb_off[i + 1]; q < e; ++q) {
            const int b = fb_idx[q];
            real d[DIM];
            const real r2 = diff_r2(pi, bpos + (long long)b * DIM, d);
            if (r2 < rmax2) {
                const real r = sqrt(r2);
                const real pb = boundary_pressure(p_fw, p_dummy, nf, nw, b);
                const real s_sym = coef * (P + pb) / max_tiny(r * r) * weight(r, re_g);
                const real s = model == 1 ? coef * (pb - pmin) / max_tiny(r * r) * weight(r, re_g) : s_sym;
#pragma unroll
                for (int k = 0; k < DIM; ++k) {
                    gb[k] += d[k] * s;
                    ws[k] += d[k] * s_sym;
                }
            }
        }
#pragma unroll
        for (int k = 0; k < DIM; ++k) {
            grad_out[(long long)i * DIM + k] = g[k] + gb[k];
            wb[k] = (double)ws[k];
        }
    }
#pragma unroll
    for (int k = 0; k < DIM; ++k) block_atomic_add(wall_out + k, wb[k]);
}

// Collision model (Lee et al. 2011): approaching pairs closer than `dist` lose (1 + e) of their normal
// relative velocity (shared equally between two fluid particles; walls and dummies are fixed).
// wall_out (DIM doubles, zeroed) += minus the boundary impulses.
extern "C" __global__ void collision(const real* __restrict__ pos, const real* __restrict__ vel,
                                     const real* __restrict__ bpos, LISTS, const int nf, const real rmax2,
                                     const real dist, const real restitution, real* __restrict__ dv_out,
                                     double* __restrict__ wall_out) {
    const int i = blockIdx.x * blockDim.x + threadIdx.x;
    double wb[DIM];
#pragma unroll
    for (int k = 0; k < DIM; ++k) wb[k] = 0.0;
    if (i < nf) {
        const real* pi = pos + (long long)i * DIM;
        real ui[DIM], dv[DIM];
#pragma unroll
        for (int k = 0; k < DIM; ++k) { ui[k] = vel[(long long)i * DIM + k]; dv[k] = 0; }
        for (int q = ff_off[i], e = ff_off[i + 1]; q < e; ++q) {
            const int j = ff_idx[q];
            real d[DIM];
            const real r2 = diff_r2(pi, pos + (long long)j * DIM, d);
            if (r2 < rmax2) {
                const real r = sqrt(r2);
                if (r < dist) {
                    real vn = 0;
#pragma unroll
                    for (int k = 0; k < DIM; ++k) vn += (vel[(long long)j * DIM + k] - ui[k]) * (d[k] / r);
                    if (vn < 0) {
                        const real s = (real)0.5 * ((real)1.0 + restitution) * vn;
#pragma unroll
                        for (int k = 0; k < DIM; ++k) dv[k] += s * (d[k] / r);
                    }
                }
            }
        }
        for (int q = fb_off[i], e = fb_off[i + 1]; q < e; ++q) {
            real d[DIM];
            const real r2 = diff_r2(pi, bpos + (long long)fb_idx[q] * DIM, d);
            if (r2 < rmax2) {
                const real r = sqrt(r2);
                if (r < dist) {
                    real vn = 0;
#pragma unroll
                    for (int k = 0; k < DIM; ++k) vn += ui[k] * (d[k] / r);
                    vn = -vn;
                    if (vn < 0) {
                        const real s = ((real)1.0 + restitution) * vn;
#pragma unroll
                        for (int k = 0; k < DIM; ++k) {
                            const real imp = s * (d[k] / r);
                            dv[k] += imp;
                            wb[k] -= (double)imp;
                        }
                    }
                }
            }
        }
#pragma unroll
        for (int k = 0; k < DIM; ++k) dv_out[(long long)i * DIM + k] = dv[k];
    }
#pragma unroll
    for (int k = 0; k < DIM; ++k) block_atomic_add(wall_out + k, wb[k]);
}
