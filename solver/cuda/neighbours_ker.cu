// Neighbour search on the GPU by cell lists (launchers: solver/cuda/backend_cupy.py, class Kernels).
//
// Cells have the size h = r_max + skin; points are sorted by cell id (cupy.argsort), and each query
// point collects the candidate indices of source points within h over its 3^DIM adjacent cells,
// in two passes: count (fill == 0), then fill at the offsets of the exclusive scan of the counts.
#include "mps_common.cuh"

extern "C" __global__ void cell_index(const real* __restrict__ pos, const int n, const real ox, const real oy,
                                      const real oz, const real inv_h, const int nx, const int ny, const int nz,
                                      int* __restrict__ cell) {
    const int i = blockIdx.x * blockDim.x + threadIdx.x;
    if (i >= n) return;
    int c[3];
    cell_coords(pos + (long long)i * DIM, ox, oy, oz, inv_h, nx, ny, nz, c);
    cell[i] = (c[2] * ny + c[1]) * nx + c[0];
}

// out (one unsigned long long, zeroed by the caller) = bits of max_i |pos_i - ref_i|^2
extern "C" __global__ void max_displacement2(const real* __restrict__ pos, const real* __restrict__ ref,
                                             const int n, unsigned long long* __restrict__ out) {
    const int i = blockIdx.x * blockDim.x + threadIdx.x;
    double v = 0.0;
    if (i < n) {
        real d[DIM];
        v = (double)diff_r2(ref + (long long)i * DIM, pos + (long long)i * DIM, d);
        if (!(v >= 0.0)) v = 1e300;   // NaN: force a rebuild (the simulation's check reports it)
    }
    block_atomic_max_nonneg(out, v);
}

// Candidates of each query point q_i among the source points (sorted by cell: order[start[c]..start[c+1]]).
// self_exclude: the query and source sets are the same (skip j == i).
// fill == 0: write counts[i]; else write the candidates at idx[offsets[i]...].
extern "C" __global__ void candidates(const real* __restrict__ q, const int nq, const real* __restrict__ src,
                                      const int* __restrict__ order, const int* __restrict__ start,
                                      const int self_exclude, const real rcut2, const real ox, const real oy,
                                      const real oz, const real inv_h, const int nx, const int ny, const int nz,
                                      int* __restrict__ counts, const int* __restrict__ offsets,
                                      int* __restrict__ idx, const int fill) {
    const int i = blockIdx.x * blockDim.x + threadIdx.x;
    if (i >= nq) return;
    const real* qi = q + (long long)i * DIM;
    int c[3];
    cell_coords(qi, ox, oy, oz, inv_h, nx, ny, nz, c);
    int cnt = 0;
    int* out = fill ? idx + offsets[i] : (int*)0;
    FOR_ADJACENT_CELLS(c, nx, ny, nz, cell) {
        const int e = start[cell + 1];
        for (int k = start[cell]; k < e; ++k) {
            const int j = order[k];
            if (self_exclude && j == i) continue;
            real d[DIM];
            if (diff_r2(qi, src + (long long)j * DIM, d) < rcut2) {
                if (out) out[cnt] = j;
                ++cnt;
            }
        }
    }
    if (!fill) counts[i] = cnt;
}
