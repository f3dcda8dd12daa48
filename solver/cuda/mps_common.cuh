// Shared device helpers of the CuPy backend's RawKernels (solver/cuda/*.cu).
//
// Compile-time defines (set by solver/cuda/backend_cupy.py, one module per configuration):
//   DIM        2 or 3
//   REAL       particle real type (double, or float for float32/mixed)
//   CGREAL     PPE matrix / CG real type (double, or float for float32)
//   KERNEL_ID  weight function W(r) of eq. 3: its explicit id in solver/kernels.py
//              (solver.kernels.kernel_code): 0 = koshizuka, 1 = tian_wan, 2 = tian_wan_smooth
#pragma once

#ifndef DIM
#error "DIM must be defined (2 or 3)"
#endif
#ifndef REAL
#define REAL double
#endif
#ifndef CGREAL
#define CGREAL double
#endif
#ifndef KERNEL_ID
#error "KERNEL_ID must be defined"
#endif

typedef REAL real;
typedef CGREAL cgreal;

#define KERNEL_KOSHIZUKA 0
#define KERNEL_TIAN_WAN 1
#define KERNEL_TIAN_WAN_SMOOTH 2

// W(r) >= 0, zero for r >= re (solver/kernels.py).
__device__ __forceinline__ real weight(real r, real re) {
#if KERNEL_ID == KERNEL_TIAN_WAN
    real w = re / ((real)0.85 * r + (real)0.15 * re) - (real)1.0;
    return r < re ? w : (real)0.0;
#elif KERNEL_ID == KERNEL_TIAN_WAN_SMOOTH
    real s = (real)0.85 * r + (real)0.15 * re;
    real w = (re - s) * (re - s) / (s * re);   // = re / s + s / re - 2, without its cancellation near re
    return r < re ? w : (real)0.0;
#elif KERNEL_ID == KERNEL_KOSHIZUKA
    real fl = (real)1e-3 * re;
    real rr = r > fl ? r : fl;
    return r < re ? (re / rr - (real)1.0) : (real)0.0;
#else
#error "unknown KERNEL_ID"
#endif
}

// Wendland's C2 function of support h, 1 at r = 0 (solver.kernels.wendland_c2): the density term's smooth estimate.
__device__ __forceinline__ real wendland_c2(real r, real h) {
    const real q = r / h;
    if (q >= (real)1.0) return (real)0.0;
    const real a = (real)1.0 - q, a2 = a * a;
    return a2 * a2 * ((real)1.0 + (real)4.0 * q);
}

// d = b - a for points stored as DIM consecutive reals; returns |d|^2 (same operation order everywhere).
__device__ __forceinline__ real diff_r2(const real* __restrict__ a, const real* __restrict__ b, real* d) {
    real r2 = (real)0.0;
#pragma unroll
    for (int k = 0; k < DIM; ++k) {
        d[k] = b[k] - a[k];
    }
#pragma unroll
    for (int k = 0; k < DIM; ++k) {
        r2 = r2 + d[k] * d[k];
    }
    return r2;
}

// floor of |r| and |r|^2 in denominators (NumPy's xp.maximum(., 1e-300); the smallest normal float in float32)
#define REAL_TINY ((sizeof(real) == 8) ? (real)1e-300 : (real)1.17549435e-38f)
__device__ __forceinline__ real max_tiny(real v) {
    return v > REAL_TINY ? v : REAL_TINY;
}

// ---- reductions: warp shuffle, then shared memory, then one atomic per block ------------------
template <typename T>
__device__ __forceinline__ T warp_sum(T v) {
#pragma unroll
    for (int off = 16; off > 0; off >>= 1) v += __shfl_down_sync(0xffffffffu, v, off);
    return v;
}

// Sum of v over the block (blockDim.x a multiple of 32, at most 1024); valid in thread 0.
template <typename T>
__device__ __forceinline__ T block_sum(T v) {
    __shared__ T partial[32];
    const int lane = threadIdx.x & 31, warp = threadIdx.x >> 5;
    v = warp_sum(v);
    __syncthreads();   // partial[] may still be read by a previous call
    if (lane == 0) partial[warp] = v;
    __syncthreads();
    const int nw = (blockDim.x + 31) >> 5;
    v = (threadIdx.x < nw) ? partial[threadIdx.x] : (T)0;
    if (warp == 0) v = warp_sum(v);
    return v;
}

// atomicAdd of the block's sum into *out (one atomic per block).
template <typename T>
__device__ __forceinline__ void block_atomic_add(T* out, T v) {
    T s = block_sum(v);
    if (threadIdx.x == 0) atomicAdd(out, s);
}

// ---- cell grid: cells of size h >= r_max + skin, cell id = (cz * ny + cy) * nx + cx --------------
__device__ __forceinline__ int clampi(int v, int lo, int hi) { return v < lo ? lo : (v > hi ? hi : v); }

__device__ __forceinline__ void cell_coords(const real* p, const real ox, const real oy, const real oz,
                                            const real inv_h, const int nx, const int ny, const int nz,
                                            int* c) {
    c[0] = clampi((int)floor((p[0] - ox) * inv_h), 0, nx - 1);
    c[1] = clampi((int)floor((p[1] - oy) * inv_h), 0, ny - 1);
#if DIM == 3
    c[2] = clampi((int)floor((p[2] - oz) * inv_h), 0, nz - 1);
#else
    c[2] = 0;
#endif
}

// max reduction of non-negative doubles through their bit patterns (ordered like the values)
__device__ __forceinline__ double warp_max(double v) {
#pragma unroll
    for (int off = 16; off > 0; off >>= 1) v = fmax(v, __shfl_down_sync(0xffffffffu, v, off));
    return v;
}

__device__ __forceinline__ void block_atomic_max_nonneg(unsigned long long* out, double v) {
    __shared__ double partial[32];
    const int lane = threadIdx.x & 31, warp = threadIdx.x >> 5;
    v = warp_max(v);
    __syncthreads();
    if (lane == 0) partial[warp] = v;
    __syncthreads();
    const int nw = (blockDim.x + 31) >> 5;
    v = (threadIdx.x < nw) ? partial[threadIdx.x] : 0.0;
    if (warp == 0) v = warp_max(v);
    if (threadIdx.x == 0) atomicMax(out, (unsigned long long)__double_as_longlong(v));
}

// Loop over the cells adjacent to cell c (3^DIM of them, clipped to the grid).
#if DIM == 3
#define FOR_ADJACENT_CELLS(c, nx, ny, nz, cell)                                          \
    for (int _dz = -1; _dz <= 1; ++_dz)                                                \
        for (int _dy = -1; _dy <= 1; ++_dy)                                            \
            for (int _dx = -1; _dx <= 1; ++_dx)                                        \
                if (c[0] + _dx >= 0 && c[0] + _dx < nx && c[1] + _dy >= 0 && c[1] + _dy < ny && \
                    c[2] + _dz >= 0 && c[2] + _dz < nz)                                \
                    for (int cell = ((c[2] + _dz) * ny + (c[1] + _dy)) * nx + (c[0] + _dx), _once = 1; \
                         _once; _once = 0)
#else
#define FOR_ADJACENT_CELLS(c, nx, ny, nz, cell)                                          \
    for (int _dy = -1; _dy <= 1; ++_dy)                                                \
        for (int _dx = -1; _dx <= 1; ++_dx)                                            \
            if (c[0] + _dx >= 0 && c[0] + _dx < nx && c[1] + _dy >= 0 && c[1] + _dy < ny) \
                for (int cell = (c[1] + _dy) * nx + (c[0] + _dx), _once = 1; _once; _once = 0)
#endif
