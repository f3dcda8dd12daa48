// Gather-style particle operators: one thread per particle (row), looping over its candidate lists.
// Launchers: solver/cuda/backend_cupy.py (class Kernels).  Definitions: solver/backend_numpy.py.
//
// Candidate lists (CSR, rebuilt by neighbours_ker.cu when the skin is used up):
//   ff_off/ff_idx  fluid i -> fluid j (both directions)
//   fb_off/fb_idx  fluid i -> boundary b (0..Nw+Nd-1; b < Nw wall, else dummy)
//   wf_off/wf_idx  wall w  -> fluid i
// Pairs count where |r_ij|^2 < r_max^2 at the current positions (as every backend).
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

// acc_i = coef sum_j (u_j - u_i) W_l + coef_near sum_j (u_j - u_i) W_l [near_i | near_j]
//         + coef_wall sum_b (0 - u_i) W_l  (coef = (nu + nu_fluid) 2D/(n0 lambda0) and coef_near = 0 when the
// filter takes every fluid pair, masked = 0; coef = nu 2D/(n0 lambda0) and coef_near = nu_fluid 2D/(n0 lambda0)
// when it takes the pairs with a near-surface end, masked = 1 (solver.operators.near_surface_pairs);
// coef_wall = nu 2D/(n0 lambda0): numerics.velocity_filter acts on the fluid pairs only);
// wall_out (DIM doubles, zeroed) += -sum_i coef_wall sum_b (0 - u_i) W_l
extern "C" __global__ void viscous(const real* __restrict__ pos, const real* __restrict__ vel,
                                   const real* __restrict__ bpos, LISTS, const int nf, const real rmax2,
                                   const real re_l, const real coef, const real coef_wall,
                                   const unsigned char* __restrict__ near, const int masked, const real coef_near,
                                   real* __restrict__ acc_out,
                                   double* __restrict__ wall_out) {
    const int i = blockIdx.x * blockDim.x + threadIdx.x;
    double wb[DIM];
#pragma unroll
    for (int k = 0; k < DIM; ++k) wb[k] = 0.0;
    if (i < nf) {
        const real* pi = pos + (long long)i * DIM;
        real ui[DIM], a[DIM], an[DIM], ab[DIM];
#pragma unroll
        for (int k = 0; k < DIM; ++k) { ui[k] = vel[(long long)i * DIM + k]; a[k] = 0; an[k] = 0; ab[k] = 0; }
        const bool near_i = masked && near[i];
        for (int q = ff_off[i], e = ff_off[i + 1]; q < e; ++q) {
            const int j = ff_idx[q];
            real d[DIM];
            const real r2 = diff_r2(pi, pos + (long long)j * DIM, d);
            if (r2 < rmax2) {
                const real w = weight(sqrt(r2), re_l);
#pragma unroll
                for (int k = 0; k < DIM; ++k) a[k] += (vel[(long long)j * DIM + k] - ui[k]) * w;
                if (masked && (near_i || near[j])) {
#pragma unroll
                    for (int k = 0; k < DIM; ++k) an[k] += (vel[(long long)j * DIM + k] - ui[k]) * w;
                }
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
            acc_out[(long long)i * DIM + k] = masked ? coef * a[k] + coef_near * an[k] + coef_wall * ab[k]
                                                     : coef * a[k] + coef_wall * ab[k];
            wb[k] = -(double)(coef_wall * ab[k]);
        }
    }
#pragma unroll
    for (int k = 0; k < DIM; ++k) block_atomic_add(wall_out + k, wb[k]);
}

// <div u> of fluid and wall rows: coef (u_j - u_i).(r_j - r_i) / r^2 W_g (coef = D/n0); dummies excluded.
// normal_walls: a fluid row's wall pairs take (u_i . n_w) n_w (solver.operators.wall_normal_velocity;
// wall_normal (Nw, DIM) the tank surface's outward unit normals); wall rows always take u_i.
extern "C" __global__ void divergence_rows(const real* __restrict__ pos, const real* __restrict__ vel,
                                           const real* __restrict__ bpos, LISTS, const int* __restrict__ wf_off,
                                           const int* __restrict__ wf_idx, const int nf, const int nw,
                                           const real rmax2, const real re_g, const real coef,
                                           const real* __restrict__ wall_normal, const int normal_walls,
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
                if (normal_walls) {
                    const real* nb = wall_normal + (long long)b * DIM;
                    real un = 0, nd = 0;
#pragma unroll
                    for (int k = 0; k < DIM; ++k) { un += ui[k] * nb[k]; nd += nb[k] * d[k]; }
                    dot = -un * nd;
                } else {
#pragma unroll
                    for (int k = 0; k < DIM; ++k) dot += (-ui[k]) * d[k];
                }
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

// Gradient models (solver.gradients.GRADIENT_MODELS[name].code)
#define MODEL_SYMMETRIC 0
#define MODEL_MIN_PRESSURE 1
#define MODEL_CORRECTED 2
#define MODEL_CORRECTED_MIN_PRESSURE 3

// m += d (x) d W / r^2: one neighbour's term of the moment matrix (row-major DIM x DIM, before D/n0)
__device__ __forceinline__ void moment_add(real* m, const real* d, const real w_r2) {
#pragma unroll
    for (int k = 0; k < DIM; ++k) {
        const real e = d[k] * w_r2;
#pragma unroll
        for (int l = 0; l < DIM; ++l) m[k * DIM + l] += e * d[l];
    }
}

// c = M^-1 (cofactors over the determinant) where det M >= min_det, else the identity
// (solver.operators.correction_matrix); m and c row-major DIM x DIM
__device__ __forceinline__ void invert_or_identity(const real* m, const real min_det, real* c) {
#if DIM == 2
    const real det = m[0] * m[3] - m[1] * m[2];
    if (det >= min_det) {
        c[0] = m[3] / det;
        c[1] = -m[1] / det;
        c[2] = -m[2] / det;
        c[3] = m[0] / det;
        return;
    }
#else
    const real c00 = m[4] * m[8] - m[5] * m[7], c01 = m[5] * m[6] - m[3] * m[8], c02 = m[3] * m[7] - m[4] * m[6];
    const real det = m[0] * c00 + m[1] * c01 + m[2] * c02;
    if (det >= min_det) {
        c[0] = c00 / det;
        c[1] = (m[2] * m[7] - m[1] * m[8]) / det;
        c[2] = (m[1] * m[5] - m[2] * m[4]) / det;
        c[3] = c01 / det;
        c[4] = (m[0] * m[8] - m[2] * m[6]) / det;
        c[5] = (m[2] * m[3] - m[0] * m[5]) / det;
        c[6] = c02 / det;
        c[7] = (m[1] * m[6] - m[0] * m[7]) / det;
        c[8] = (m[0] * m[4] - m[1] * m[3]) / det;
        return;
    }
#endif
#pragma unroll
    for (int k = 0; k < DIM * DIM; ++k) c[k] = (k % (DIM + 1) == 0) ? (real)1 : (real)0;
}

// C_i of the corrected gradient models (Backend.correction_matrix in solver/protocol.py): the inverse of
// M_i = coef sum_j W_g (r_j - r_i) (x) (r_j - r_i) / r^2 over fluid, wall and dummy neighbours
// (coef = D/n0), the identity where det M_i < min_det; c_out (Nf, DIM, DIM)
extern "C" __global__ void correction_matrix(const real* __restrict__ pos, const real* __restrict__ bpos, LISTS,
                                             const int nf, const real rmax2, const real re_g, const real coef,
                                             const real min_det, real* __restrict__ c_out) {
    const int i = blockIdx.x * blockDim.x + threadIdx.x;
    if (i >= nf) return;
    const real* pi = pos + (long long)i * DIM;
    real m[DIM * DIM], c[DIM * DIM];
#pragma unroll
    for (int k = 0; k < DIM * DIM; ++k) m[k] = 0;
    for (int q = ff_off[i], e = ff_off[i + 1]; q < e; ++q) {
        real d[DIM];
        const real r2 = diff_r2(pi, pos + (long long)ff_idx[q] * DIM, d);
        if (r2 < rmax2) {
            const real r = sqrt(r2);
            moment_add(m, d, weight(r, re_g) / max_tiny(r * r));
        }
    }
    for (int q = fb_off[i], e = fb_off[i + 1]; q < e; ++q) {
        real d[DIM];
        const real r2 = diff_r2(pi, bpos + (long long)fb_idx[q] * DIM, d);
        if (r2 < rmax2) {
            const real r = sqrt(r2);
            moment_add(m, d, weight(r, re_g) / max_tiny(r * r));
        }
    }
#pragma unroll
    for (int k = 0; k < DIM * DIM; ++k) m[k] *= coef;
    invert_or_identity(m, min_det, c);
#pragma unroll
    for (int k = 0; k < DIM * DIM; ++k) c_out[(long long)i * DIM * DIM + k] = c[k];
}

// <grad P>_i over fluid, wall and dummy neighbours (solver.gradients):
//   MODEL_SYMMETRIC (eq. 4):               sum_j coef (P_i + P_j) / r^2 (r_j - r_i) W_g
//   MODEL_MIN_PRESSURE (K&O 1996):         sum_j coef (P_j - P^_i) / r^2 (r_j - r_i) W_g,
//                                          P^_i = min(P_i, P_j over the neighbours with W_g > 0)
//   MODEL_CORRECTED:                       C_i sum_j coef (P_j - P_i) / r^2 (r_j - r_i) W_g
//   MODEL_CORRECTED_MIN_PRESSURE:          C_i sum_j coef (P_j - P_i + eps (P_i - P^_i)) / r^2 (r_j - r_i) W_g,
//                                          as NumPy: (P_j - P^_i) eps + (1 - eps) (P_j - P_i) where eps != 1
// with C_i as in correction_matrix (its moment sum accumulated in the same pass, min_det its threshold).
// wall_out (DIM doubles, zeroed) += the eq. 4 fluid-boundary terms coef (P_i + P_b) / r^2 (r_b - r_i) W_g
// summed, in every model (the liquid's pressure force on the tank, Backend.pressure_gradient in solver/protocol.py)
__device__ __forceinline__ real boundary_pressure(const real* __restrict__ p_fw, const real* __restrict__ p_dummy,
                                                  const int nf, const int nw, const int b) {
    return b < nw ? p_fw[nf + b] : p_dummy[b - nw];
}

extern "C" __global__ void pressure_gradient(const real* __restrict__ pos, const real* __restrict__ p_fw,
                                             const real* __restrict__ p_dummy, const real* __restrict__ bpos,
                                             LISTS, const int nf, const int nw, const real rmax2,
                                             const real re_g, const real coef, const int model, const real eps,
                                             const real min_det, const real* __restrict__ bnormal,
                                             const int wall_normal, real* __restrict__ grad_out,
                                             double* __restrict__ wall_out) {
    const int i = blockIdx.x * blockDim.x + threadIdx.x;
    const bool use_min = model == MODEL_MIN_PRESSURE || model == MODEL_CORRECTED_MIN_PRESSURE;
    const bool corrected = model == MODEL_CORRECTED || model == MODEL_CORRECTED_MIN_PRESSURE;
    const bool blend = model == MODEL_CORRECTED_MIN_PRESSURE && eps != (real)1;
    double wb[DIM];
#pragma unroll
    for (int k = 0; k < DIM; ++k) wb[k] = 0.0;
    if (i < nf) {
        const real* pi = pos + (long long)i * DIM;
        const real P = p_fw[i];
        real pmin = P;   // the reference pressure of the difference models: P_i (corrected) or P^_i
        if (use_min) {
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
        real g[DIM], gb[DIM], ws[DIM], m[DIM * DIM];
#pragma unroll
        for (int k = 0; k < DIM; ++k) { g[k] = 0; gb[k] = 0; ws[k] = 0; }
#pragma unroll
        for (int k = 0; k < DIM * DIM; ++k) m[k] = 0;
        for (int q = ff_off[i], e = ff_off[i + 1]; q < e; ++q) {
            const int j = ff_idx[q];
            real d[DIM];
            const real r2 = diff_r2(pi, pos + (long long)j * DIM, d);
            if (r2 < rmax2) {
                const real r = sqrt(r2);
                const real pj = p_fw[j];
                real ps = model == MODEL_SYMMETRIC ? P + pj : pj - pmin;
                if (blend) ps = ps * eps + ((real)1 - eps) * (pj - P);
                const real s = coef * ps / max_tiny(r * r) * weight(r, re_g);
#pragma unroll
                for (int k = 0; k < DIM; ++k) g[k] += d[k] * s;
                if (corrected) moment_add(m, d, weight(r, re_g) / max_tiny(r * r));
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
                if (wall_normal && use_min) {
                    // numerics.wall_repulsion 'normal': P_b - P^_i = (P_b - P_i) + eps (P_i - P^_i), the second
                    // part along the boundary particle's outward normal n_b
                    const real f = coef / max_tiny(r * r) * weight(r, re_g);
                    const real s_diff = f * (pb - P);
                    const real s_rep = f * (blend ? eps : (real)1) * (P - pmin);
                    const real* nb_b = bnormal + (long long)b * DIM;
                    real dn = 0;
#pragma unroll
                    for (int k = 0; k < DIM; ++k) dn += d[k] * nb_b[k];
#pragma unroll
                    for (int k = 0; k < DIM; ++k) {
                        gb[k] += d[k] * s_diff + dn * nb_b[k] * s_rep;
                        ws[k] += d[k] * s_sym;
                    }
                } else {
                    real pd = pb - pmin;
                    if (blend) pd = pd * eps + ((real)1 - eps) * (pb - P);
                    const real s = model != MODEL_SYMMETRIC ? coef * pd / max_tiny(r * r) * weight(r, re_g) : s_sym;
#pragma unroll
                    for (int k = 0; k < DIM; ++k) {
                        gb[k] += d[k] * s;
                        ws[k] += d[k] * s_sym;
                    }
                }
                if (corrected) moment_add(m, d, weight(r, re_g) / max_tiny(r * r));
            }
        }
        real out[DIM];
#pragma unroll
        for (int k = 0; k < DIM; ++k) {
            out[k] = g[k] + gb[k];
            wb[k] = (double)ws[k];
        }
        if (corrected) {
            real c[DIM * DIM];
#pragma unroll
            for (int k = 0; k < DIM * DIM; ++k) m[k] *= coef;
            invert_or_identity(m, min_det, c);
#pragma unroll
            for (int k = 0; k < DIM; ++k) {
                real v = 0;
#pragma unroll
                for (int l = 0; l < DIM; ++l) v += c[k * DIM + l] * out[l];
                grad_out[(long long)i * DIM + k] = v;
            }
        } else {
#pragma unroll
            for (int k = 0; k < DIM; ++k) grad_out[(long long)i * DIM + k] = out[k];
        }
    }
#pragma unroll
    for (int k = 0; k < DIM; ++k) block_atomic_add(wall_out + k, wb[k]);
}

// Particle shifting (Backend.shifting_vectors in solver/protocol.py), fluid rows, over fluid, wall and dummy neighbours:
//   grad_out = coef_g sum_j (r_j - r_i) / r^2 W_g   (<grad 1>, coef_g = D/n0_g)
//   f_out    = coef_n sum_j (r_i - r_j) / r W_n     (F of eq. 8, coef_n = D/n0_n)
extern "C" __global__ void shifting_vectors(const real* __restrict__ pos, const real* __restrict__ bpos, LISTS,
                                            const int nf, const real rmax2, const real re_g, const real re_n,
                                            const real coef_g, const real coef_n, real* __restrict__ grad_out,
                                            real* __restrict__ f_out) {
    const int i = blockIdx.x * blockDim.x + threadIdx.x;
    if (i >= nf) return;
    const real* pi = pos + (long long)i * DIM;
    real g[DIM], f[DIM];
#pragma unroll
    for (int k = 0; k < DIM; ++k) { g[k] = 0; f[k] = 0; }
    for (int q = ff_off[i], e = ff_off[i + 1]; q < e; ++q) {
        real d[DIM];
        const real r2 = diff_r2(pi, pos + (long long)ff_idx[q] * DIM, d);
        if (r2 < rmax2) {
            const real r = sqrt(r2), sg = weight(r, re_g) / max_tiny(r * r), sn = weight(r, re_n) / max_tiny(r);
#pragma unroll
            for (int k = 0; k < DIM; ++k) { g[k] += d[k] * sg; f[k] -= d[k] * sn; }
        }
    }
    for (int q = fb_off[i], e = fb_off[i + 1]; q < e; ++q) {
        real d[DIM];
        const real r2 = diff_r2(pi, bpos + (long long)fb_idx[q] * DIM, d);
        if (r2 < rmax2) {
            const real r = sqrt(r2), sg = weight(r, re_g) / max_tiny(r * r), sn = weight(r, re_n) / max_tiny(r);
#pragma unroll
            for (int k = 0; k < DIM; ++k) { g[k] += d[k] * sg; f[k] -= d[k] * sn; }
        }
    }
#pragma unroll
    for (int k = 0; k < DIM; ++k) {
        grad_out[(long long)i * DIM + k] = coef_g * g[k];
        f_out[(long long)i * DIM + k] = coef_n * f[k];
    }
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

// c sum_j W_l(r_ij) v_j over fluid neighbours j of each fluid (ff lists) and wall row (wf lists), times keep:
// the right-hand side's share of non-zero Dirichlet values (Backend.dirichlet_coupling in solver/protocol.py; v = 0 on kept rows)
extern "C" __global__ void dirichlet_coupling(const real* __restrict__ pos, const real* __restrict__ bpos, LISTS,
                                              const int* __restrict__ wf_off, const int* __restrict__ wf_idx,
                                              const int nf, const int nw, const real rmax2, const real re_l,
                                              const real c, const real* __restrict__ v,
                                              const unsigned char* __restrict__ keep, real* __restrict__ out) {
    const int t = blockIdx.x * blockDim.x + threadIdx.x;
    if (t >= nf + nw) return;
    real s = 0;
    if (t < nf) {
        const real* pi = pos + (long long)t * DIM;
        for (int q = ff_off[t], e = ff_off[t + 1]; q < e; ++q) {
            const int j = ff_idx[q];
            real d[DIM];
            const real r2 = diff_r2(pi, pos + (long long)j * DIM, d);
            if (r2 < rmax2) s += weight(sqrt(r2), re_l) * v[j];
        }
    } else {
        const int w = t - nf;
        const real* pw = bpos + (long long)w * DIM;
        for (int q = wf_off[w], e = wf_off[w + 1]; q < e; ++q) {
            const int i = wf_idx[q];
            real d[DIM];
            const real r2 = diff_r2(pos + (long long)i * DIM, pw, d);
            if (r2 < rmax2) s += weight(sqrt(r2), re_l) * v[i];
        }
    }
    out[t] = keep[t] ? c * s : (real)0;
}

// static + sum_i W_l(r_wi) (r_w - r_i) over the fluid neighbours of each wall particle (Backend.wall_moment in solver/protocol.py)
extern "C" __global__ void wall_moment(const real* __restrict__ pos, const real* __restrict__ bpos,
                                       const int* __restrict__ wf_off, const int* __restrict__ wf_idx, const int nw,
                                       const real rmax2, const real re_l, const real* __restrict__ stat,
                                       real* __restrict__ out) {
    const int w = blockIdx.x * blockDim.x + threadIdx.x;
    if (w >= nw) return;
    const real* pw = bpos + (long long)w * DIM;
    real m[DIM];
#pragma unroll
    for (int k = 0; k < DIM; ++k) m[k] = 0;
    for (int q = wf_off[w], e = wf_off[w + 1]; q < e; ++q) {
        const int i = wf_idx[q];
        real d[DIM];
        const real r2 = diff_r2(pos + (long long)i * DIM, pw, d);   // d = r_w - r_i
        if (r2 < rmax2) {
            const real wt = weight(sqrt(r2), re_l);
#pragma unroll
            for (int k = 0; k < DIM; ++k) m[k] += wt * d[k];
        }
    }
#pragma unroll
    for (int k = 0; k < DIM; ++k) out[(long long)w * DIM + k] = stat[(long long)w * DIM + k] + m[k];
}

// S_i = sum_j W_l(r_ij) r_ij^2 of each fluid particle over its fluid, wall and dummy neighbours
// (Backend.laplacian_second_moment in solver/protocol.py; solver.operators.second_moment)
extern "C" __global__ void laplacian_second_moment(const real* __restrict__ pos, const real* __restrict__ bpos, LISTS,
                                                   const int nf, const real rmax2, const real re_l,
                                                   real* __restrict__ out) {
    const int i = blockIdx.x * blockDim.x + threadIdx.x;
    if (i >= nf) return;
    const real* pi = pos + (long long)i * DIM;
    real s = 0;
    for (int q = ff_off[i], e = ff_off[i + 1]; q < e; ++q) {
        real d[DIM];
        const real r2 = diff_r2(pi, pos + (long long)ff_idx[q] * DIM, d);
        if (r2 < rmax2) s += weight(sqrt(r2), re_l) * r2;
    }
    for (int q = fb_off[i], e = fb_off[i + 1]; q < e; ++q) {
        real d[DIM];
        const real r2 = diff_r2(pi, bpos + (long long)fb_idx[q] * DIM, d);
        if (r2 < rmax2) s += weight(sqrt(r2), re_l) * r2;
    }
    out[i] = s;
}

// M_i = sum_j W_l(r_ij) (r_j - r_i) over the PPE neighbours of each fluid particle: fluid and wall, not the dummies
// (Backend.laplacian_first_moment in solver/protocol.py; solver.operators.first_moment)
extern "C" __global__ void laplacian_first_moment(const real* __restrict__ pos, const real* __restrict__ bpos, LISTS,
                                                  const int nf, const int nw, const real rmax2, const real re_l,
                                                  real* __restrict__ out) {
    const int i = blockIdx.x * blockDim.x + threadIdx.x;
    if (i >= nf) return;
    const real* pi = pos + (long long)i * DIM;
    real m[DIM];
#pragma unroll
    for (int k = 0; k < DIM; ++k) m[k] = 0;
    for (int q = ff_off[i], e = ff_off[i + 1]; q < e; ++q) {
        real d[DIM];
        const real r2 = diff_r2(pi, pos + (long long)ff_idx[q] * DIM, d);
        if (r2 < rmax2) {
            const real w = weight(sqrt(r2), re_l);
#pragma unroll
            for (int k = 0; k < DIM; ++k) m[k] += w * d[k];
        }
    }
    for (int q = fb_off[i], e = fb_off[i + 1]; q < e; ++q) {
        const int b = fb_idx[q];
        if (b >= nw) continue;
        real d[DIM];
        const real r2 = diff_r2(pi, bpos + (long long)b * DIM, d);
        if (r2 < rmax2) {
            const real w = weight(sqrt(r2), re_l);
#pragma unroll
            for (int k = 0; k < DIM; ++k) m[k] += w * d[k];
        }
    }
#pragma unroll
    for (int k = 0; k < DIM; ++k) out[(long long)i * DIM + k] = m[k];
}

// rho_W,i = 1 + sum_j W_C2(r_ij, h) over every neighbour of each fluid particle: fluid, wall and dummy
// (Backend.wendland_density in solver/protocol.py; solver.operators.wendland_density)
extern "C" __global__ void wendland_density(const real* __restrict__ pos, const real* __restrict__ bpos, LISTS,
                                            const int nf, const real rmax2, const real h, real* __restrict__ out) {
    const int i = blockIdx.x * blockDim.x + threadIdx.x;
    if (i >= nf) return;
    const real* pi = pos + (long long)i * DIM;
    real rho = (real)1.0;
    for (int q = ff_off[i], e = ff_off[i + 1]; q < e; ++q) {
        real d[DIM];
        const real r2 = diff_r2(pi, pos + (long long)ff_idx[q] * DIM, d);
        if (r2 < rmax2) rho += wendland_c2(sqrt(r2), h);
    }
    for (int q = fb_off[i], e = fb_off[i + 1]; q < e; ++q) {
        real d[DIM];
        const real r2 = diff_r2(pi, bpos + (long long)fb_idx[q] * DIM, d);
        if (r2 < rmax2) rho += wendland_c2(sqrt(r2), h);
    }
    out[i] = rho;
}
