// Jacobi-preconditioned conjugate gradients on the CSR PPE matrix, without host syncs per iteration.
// Launchers: solver/cuda/backend_cupy.py (CupyBackend._pcg_fast).  Reference: backend_numpy.jacobi_pcg.
//
// Two kernels per iteration k; the scalars live in one zeroed device array S (double):
//   S[0] = b.b,  S[1 + 3k] = r_k.z_k,  S[2 + 3k] = r_k.r_k,  S[3 + 3k] = p_k.A p_k
// Iteration k runs only while |r_k| / |b| > tol and k < kmax (a device-side test), so the host may queue
// more iterations than needed and read S back only every few iterations: finished iterations are no-ops
// and x stops exactly where NumPy's loop stops.
// The iteration number lives on the device too, in K (int[2]): cg_spmv reads k = K[0] and hands it to
// cg_update in K[1]; cg_update advances K[0] to k + 1 once its iteration has run.  Each kernel reads one
// slot and writes the other (one thread writes), so no block sees a half-written k.  With k off the
// argument list every launch of an iteration is the same, and the host can replay a captured CUDA graph
// of several iterations instead of launching each kernel from Python.
//   cg_spmv   (k): p_k = z_k + beta_k p_{k-1} (beta_0 = 0), Ap = A p_k, S[3+3k] += p_k.Ap
//   cg_update (k): alpha = rz_k / pAp_k, x += alpha p_k, r -= alpha Ap, z = inv r, S[1+3(k+1)] += r.z, S[2+3(k+1)] += r.r
// p_k alternates between two buffers, p0 (k even) and p1 (k odd).
// SpMV: LANES consecutive threads per row (rows of ~40 entries).  Both kernels loop grid-stride, so the host
// may launch fewer blocks than rows (CupyBackend.cg_blocks): one atomic per block and quantity on S.
#include "mps_common.cuh"

#ifndef LANES
#define LANES 8
#endif

__device__ __forceinline__ bool cg_done(const double* __restrict__ S, const int k, const double tol) {
    const double bb = S[0];
    if (bb == 0.0) return true;
    return sqrt(S[2 + 3 * k]) / sqrt(bb) <= tol;
}

template <typename T>
__device__ __forceinline__ T group_sum(T v) {
#pragma unroll
    for (int off = LANES / 2; off > 0; off >>= 1) v += __shfl_xor_sync(0xffffffffu, v, off);
    return v;
}

// r = b - A x0, z = inv r, x = x0; S[0] += b.b, S[1] += r.z, S[2] += r.r
extern "C" __global__ void cg_init(const int* __restrict__ rp, const int* __restrict__ ci,
                                   const cgreal* __restrict__ av, const cgreal* __restrict__ b,
                                   const cgreal* __restrict__ x0, const cgreal* __restrict__ inv, const int n,
                                   cgreal* __restrict__ x, cgreal* __restrict__ r, cgreal* __restrict__ z,
                                   double* __restrict__ S) {
    const int gt = blockIdx.x * blockDim.x + threadIdx.x;
    const int row = gt / LANES, lane = gt % LANES;
    cgreal s = 0;
    if (row < n) {
        for (int q = rp[row] + lane, e = rp[row + 1]; q < e; q += LANES) s += av[q] * x0[ci[q]];
    }
    s = group_sum(s);
    double bb = 0, rz = 0, rr = 0;
    if (row < n && lane == 0) {
        const cgreal bi = b[row];
        const cgreal ri = bi - s;
        const cgreal zi = inv[row] * ri;
        x[row] = x0[row];
        r[row] = ri;
        z[row] = zi;
        bb = (double)bi * (double)bi;
        rz = (double)ri * (double)zi;
        rr = (double)ri * (double)ri;
    }
    block_atomic_add(S + 0, bb);
    block_atomic_add(S + 1, rz);
    block_atomic_add(S + 2, rr);
}

extern "C" __global__ void cg_spmv(const int* __restrict__ rp, const int* __restrict__ ci,
                                   const cgreal* __restrict__ av, const cgreal* __restrict__ z,
                                   cgreal* __restrict__ p0, cgreal* __restrict__ p1,
                                   cgreal* __restrict__ ap, double* __restrict__ S, int* __restrict__ K,
                                   const int kmax, const int n, const double tol) {
    const int k = K[0];
    if (blockIdx.x == 0 && threadIdx.x == 0) K[1] = k;
    if (k >= kmax || cg_done(S, k, tol)) return;
    const cgreal* __restrict__ p_old = (k & 1) ? p0 : p1;
    cgreal* __restrict__ p_new = (k & 1) ? p1 : p0;
    const cgreal beta = k > 0 ? (cgreal)(S[1 + 3 * k] / S[1 + 3 * (k - 1)]) : (cgreal)0;
    // grid-stride over row groups (the launch may have fewer blocks than rows / (BLOCK / LANES): fewer
    // atomics on S); every lane of a warp runs the same number of rounds, as the shuffles need
    const int gt = blockIdx.x * blockDim.x + threadIdx.x;
    const int lane = gt % LANES;
    const int groups = (gridDim.x * blockDim.x) / LANES;
    const int rounds = (n + groups - 1) / groups;
    double pap = 0;
    for (int it = 0; it < rounds; ++it) {
        const int row = gt / LANES + it * groups;
        cgreal s = 0;
        if (row < n) {
            if (k > 0) {
                for (int q = rp[row] + lane, e = rp[row + 1]; q < e; q += LANES) {
                    const int j = ci[q];
                    s += av[q] * (z[j] + beta * p_old[j]);
                }
            } else {
                for (int q = rp[row] + lane, e = rp[row + 1]; q < e; q += LANES) s += av[q] * z[ci[q]];
            }
        }
        s = group_sum(s);
        if (row < n && lane == 0) {
            const cgreal pi = k > 0 ? z[row] + beta * p_old[row] : z[row];
            p_new[row] = pi;
            ap[row] = s;
            pap += (double)pi * (double)s;
        }
    }
    block_atomic_add(S + 3 + 3 * k, pap);
}

extern "C" __global__ void cg_update(cgreal* __restrict__ x, cgreal* __restrict__ r, cgreal* __restrict__ z,
                                     const cgreal* __restrict__ inv, const cgreal* __restrict__ p0,
                                     const cgreal* __restrict__ p1, const cgreal* __restrict__ ap,
                                     double* __restrict__ S, int* __restrict__ K, const int kmax, const int n,
                                     const double tol) {
    const int k = K[1];
    if (k >= kmax || cg_done(S, k, tol)) return;
    if (blockIdx.x == 0 && threadIdx.x == 0) K[0] = k + 1;
    const cgreal* __restrict__ p = (k & 1) ? p1 : p0;
    const double alpha_d = S[1 + 3 * k] / S[3 + 3 * k];
    const cgreal alpha = (cgreal)alpha_d;
    double rz = 0, rr = 0;
    for (int i = blockIdx.x * blockDim.x + threadIdx.x, stride = gridDim.x * blockDim.x; i < n; i += stride) {
        x[i] += alpha * p[i];
        const cgreal ri = r[i] - alpha * ap[i];
        const cgreal zi = inv[i] * ri;
        r[i] = ri;
        z[i] = zi;
        rz += (double)ri * (double)zi;
        rr += (double)ri * (double)ri;
    }
    block_atomic_add(S + 1 + 3 * (k + 1), rz);
    block_atomic_add(S + 2 + 3 * (k + 1), rr);
}
