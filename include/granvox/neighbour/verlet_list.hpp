/// @file verlet_list.hpp  Verlet pair list with a skin, generic over the geometry: a periodic cell
/// (pairs through images) or open space inside walls (direct pairs only). Built by a cell list
/// (O(N): bins in fractional coordinates of the periodic cell, or over the bounding box of the
/// grains in open space) or by brute force over all pairs and images (tiny or thin periodic cells,
/// where a pair may interact through several images, and small scenes).
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>

#include "granvox/boundary/open_space.hpp"
#include "granvox/boundary/periodic.hpp"

namespace granvox {

/// How the pair list is built.
enum class neighbour_method {
    automatic, ///< cell list when every axis has >= 3 bins, brute force otherwise
    brute_force,
    cell_list,
};

/// What the Verlet list needs of a geometry: a cell matrix H that follows affine deformations
/// (needs_rebuild), whether grains a and b may interact at all (interacts(a, b)) and whether
/// there are images (then also inverse(), height(a) and for_each_image(dr, cutoff, f), as
/// periodic.hpp has them).
template <class G>
concept pair_geometry = requires(const G& g) {
    { g.cell() } -> std::convertible_to<mat<G::dim, typename G::scalar>>;
    { g.interacts(0, 1) } -> std::convertible_to<bool>;
    { G::has_images } -> std::convertible_to<bool>;
};

/// Candidate pairs (i, j, n): grain j seen from grain i through image shift n, within
/// r_i + r_j + skin. Unordered pairs appear once (i < j, or i == j with n in a half space).
/// Invariant: after update() the list holds every pair within contact range (needs_rebuild
/// states the condition under which a list survives displacements, radius growth and an affine
/// change of the cell).
///
/// Layout, for the force loops: the pairs with image n = 0 come first (k < direct(), shift 0),
/// then those with n != 0; within each part, pairs are grouped by the cell-list bin of one member
/// (spatial order, so consecutive pairs touch nearby grains). The order is a deterministic
/// function of the positions, cell, radii and skin.
template <int D, real_scalar T = double, pair_geometry Geometry = periodic<D, T>>
class verlet_list {
  public:
    using index_vec = Eigen::Matrix<int, D, 1>;

    explicit verlet_list(T skin = T(0.3), neighbour_method method = neighbour_method::automatic)
        : skin_(skin), method_(method) {}

    std::vector<int> i, j;        ///< pair members
    std::vector<index_vec> image; ///< integer image shift n of j
    std::vector<vec<D, T>> shift; ///< H n for the cell of the last build or refresh

    std::size_t size() const { return i.size(); }
    /// Pairs [0, direct()) have n = 0 (shift 0); pairs [direct(), size()) have n != 0.
    std::size_t direct() const { return n_direct_; }
    T skin() const { return skin_; }
    long builds() const { return builds_; }
    /// False when the last build met a non-finite position (the list is then empty).
    bool finite() const { return finite_; }
    bool used_cells() const { return used_cells_; }

    /// True when the list may miss a pair for these positions, cell and radii. With
    /// A = H H_ref^-1 the affine map of the cell since the build, u_k = x_k - A x_ref,k the
    /// non-affine displacements, s_min the smallest singular value of A and dr the largest radius
    /// growth, a pair outside the list (|r_ref| >= sigma_ref + skin, sigma_ref <= 2 r_max) is now
    /// at distance >= s_min (sigma_ref + skin) - 2 u_max, and its contact distance is at most
    /// sigma_ref + 2 dr. The list is exact while
    /// s_min skin - (1 - s_min)^+ 2 r_max >= 2 (u_max + dr).
    template <class Positions, class Radii>
    bool needs_rebuild(const Positions& x, const Geometry& box, const Radii& radius) const {
        if (builds_ == 0 || x.cols() != x_ref_.cols() || radius.size() != r_ref_.size())
            return true;
        T dr = 0;
        if (!std::equal(radius.data(), radius.data() + radius.size(), r_ref_.data()))
            for (Eigen::Index k = 0; k < radius.size(); ++k)
                dr = std::max(dr, radius[k] - r_ref_[k]);
        const T rmax = rmax_ref_;
        const bool same_cell = box.cell() == h_ref_;
        mat<D, T> A = mat<D, T>::Identity();
        T smin = 1;
        if (!same_cell) {
            A = box.cell() * h_ref_.inverse();
            Eigen::SelfAdjointEigenSolver<mat<D, T>> es;
            es.computeDirect(mat<D, T>(A.transpose() * A), Eigen::EigenvaluesOnly);
            using std::sqrt;
            smin = sqrt(std::max(T(0), es.eigenvalues()[0]));
        }
        using std::max;
        const T budget = (smin * skin_ - max(T(0), T(1) - smin) * T(2) * rmax) / T(2) - dr;
        if (!(budget >= T(0)))
            return true;
        const T limit = budget * budget;
        const Eigen::Index n = x.cols();
        if (same_cell) {
            // Blocks of 64 grains without an early exit inside (the compiler can pipeline them);
            // a NaN displacement fails the test (!(d <= limit)) and forces a rebuild.
            for (Eigen::Index k0 = 0; k0 < n; k0 += 64) {
                const Eigen::Index k1 = std::min(n, k0 + 64);
                bool ok = true;
                for (Eigen::Index k = k0; k < k1; ++k)
                    ok &= (x.col(k) - x_ref_.col(k)).squaredNorm() <= limit;
                if (!ok)
                    return true;
            }
        } else {
            for (Eigen::Index k = 0; k < n; ++k)
                if (!((x.col(k) - A * x_ref_.col(k)).squaredNorm() <= limit))
                    return true;
        }
        return false;
    }

    /// Makes the list valid for x, box, radius: rebuilds when needs_rebuild, otherwise refreshes
    /// the image shifts H n if the cell changed. Returns true on a rebuild.
    template <class Positions, class Radii>
    bool update(const Positions& x, const Geometry& box, const Radii& radius) {
        if (needs_rebuild(x, box, radius)) {
            build(x, box, radius);
            return true;
        }
        if (box.cell() != h_shift_) {
            for (std::size_t k = n_direct_; k < image.size(); ++k)
                shift[k] = box.cell() * image[k].template cast<T>();
            h_shift_ = box.cell();
        }
        return false;
    }

    /// Builds the list for positions x (D x N, unwrapped), the cell and radii.
    template <class Positions, class Radii>
    void build(const Positions& x, const Geometry& box, const Radii& radius) {
        i.clear();
        j.clear();
        image.clear();
        shift.clear();
        far_i_.clear();
        far_j_.clear();
        far_image_.clear();
        const Eigen::Index n = x.cols();
        finite_ = x.allFinite();
        if (!finite_) { // no list: the energy terms report a non-finite energy
            n_direct_ = 0;
            x_ref_ = x;
            r_ref_ = radius;
            h_ref_ = box.cell();
            h_shift_ = box.cell();
            ++builds_;
            return;
        }
        const T rmax = n > 0 ? radius.maxCoeff() : T(0);
        const T reach = T(2) * rmax + skin_;
        bool cells = method_ == neighbour_method::cell_list;
        const binning bin = binning_of(x, box, reach);
        if (method_ == neighbour_method::automatic)
            cells =
                n > 64 && (Geometry::has_images ? bin.bins.minCoeff() >= 3 : bin.bins.prod() > 1);
        if (Geometry::has_images && cells && bin.bins.minCoeff() < 3)
            cells = false; // a periodic cell list cannot be exact with fewer than 3 bins
        if (cells)
            build_cells(x, box, radius, bin);
        else
            build_brute(x, box, radius);
        // Pairs with n != 0 after those with n = 0.
        n_direct_ = i.size();
        i.insert(i.end(), far_i_.begin(), far_i_.end());
        j.insert(j.end(), far_j_.begin(), far_j_.end());
        image.insert(image.end(), far_image_.begin(), far_image_.end());
        shift.assign(n_direct_, vec<D, T>::Zero());
        for (std::size_t k = n_direct_; k < image.size(); ++k)
            shift.push_back(box.cell() * image[k].template cast<T>());
        used_cells_ = cells;
        x_ref_ = x;
        r_ref_ = radius;
        rmax_ref_ = rmax;
        h_ref_ = box.cell();
        h_shift_ = box.cell();
        ++builds_;
    }

  private:
    /// The bins of a cell list: fractional coordinates f = inverse (x - origin) in [0, 1) per
    /// axis for a periodic cell (origin 0, wrapped), or over the bounding box of the grains in
    /// open space (not wrapped). Every bin is at least `reach` wide in every direction.
    struct binning {
        vec<D, T> origin = vec<D, T>::Zero();
        mat<D, T> inverse = mat<D, T>::Identity();
        index_vec bins = index_vec::Ones();
    };

    template <class Positions>
    static binning binning_of(const Positions& x, const Geometry& box, T reach) {
        using std::floor;
        binning b;
        if constexpr (Geometry::has_images) {
            b.inverse = box.inverse();
            for (int a = 0; a < D; ++a)
                b.bins[a] = std::max(1, int(floor(box.height(a) / reach)));
        } else {
            if (x.cols() == 0)
                return b;
            const vec<D, T> lo = x.rowwise().minCoeff(), hi = x.rowwise().maxCoeff();
            b.origin = lo;
            for (int a = 0; a < D; ++a) {
                const T extent = hi[a] - lo[a];
                // at most ~2^20 bins in all (grains spread far apart would ask for more);
                // clamped as a floating-point number, so that no huge value reaches int
                const T nb = floor(extent / reach);
                b.bins[a] = nb >= T(1) ? int(std::min(nb, T(D == 2 ? 1024 : 101))) : 1;
                // Slightly wider than the extent so that the last grain falls inside.
                b.inverse(a, a) = T(1) / (extent + reach);
            }
        }
        return b;
    }

    /// Records pair (a, b) with image m of b (a <= b).
    void add(int a, int b, const index_vec& m) {
        if (m.isZero()) {
            i.push_back(a);
            j.push_back(b);
            image.push_back(m);
        } else {
            far_i_.push_back(a);
            far_j_.push_back(b);
            far_image_.push_back(m);
        }
    }

    template <class Positions, class Radii>
    void build_brute(const Positions& x, const Geometry& box, const Radii& radius) {
        const int n = int(x.cols());
        for (int a = 0; a < n; ++a) {
            for (int b = a; b < n; ++b) {
                if (!box.interacts(a, b))
                    continue;
                const vec<D, T> dr = x.col(b) - x.col(a);
                box.for_each_image(dr, radius[a] + radius[b] + skin_,
                                   [&](const index_vec& m, const vec<D, T>&) {
                                       if (a == b) { // own images: keep one of n, -n; skip 0
                                           int first = 0;
                                           while (first < D && m[first] == 0)
                                               ++first;
                                           if (first == D || m[first] < 0)
                                               return;
                                       }
                                       add(a, b, m);
                                   });
            }
        }
    }

    /// Cell list. Periodic: >= 3 bins on every axis, so that a pair interacts through at most one
    /// image and the 3^D neighbour bins of a bin are distinct. Open space: any number of bins,
    /// neighbour bins beyond the bounding box skipped. Grains are sorted into bins
    /// (counting sort: grain order within a bin is by index); every pair of bins is visited once
    /// through the half stencil of offsets o > 0 (first nonzero component positive) plus o = 0
    /// with the later grain of the bin, so no pair is tested twice.
    template <class Positions, class Radii>
    void build_cells(const Positions& x, const Geometry& box, const Radii& radius,
                     const binning& bin) {
        const index_vec& bins = bin.bins;
        using std::floor;
        const int n = int(x.cols());
        int total = 1;
        for (int a = 0; a < D; ++a)
            total *= bins[a];
        const std::size_t nn = std::size_t(n);
        floor_.resize(nn);
        bin_of_.resize(nn);
        start_.assign(std::size_t(total) + 1, 0);
        for (int p = 0; p < n; ++p) {
            vec<D, T> f;
            if constexpr (Geometry::has_images)
                f = bin.inverse * x.col(p); // origin 0
            else
                f = bin.inverse * (x.col(p) - bin.origin);
            int flat = 0, stride = 1;
            for (int a = 0; a < D; ++a) {
                const T fl = floor(f[a]);
                floor_[std::size_t(p)][a] = int(fl);
                const int c = std::min(bins[a] - 1, int((f[a] - fl) * T(bins[a])));
                flat += c * stride;
                stride *= bins[a];
            }
            bin_of_[std::size_t(p)] = flat;
            ++start_[std::size_t(flat) + 1];
        }
        for (int c = 0; c < total; ++c)
            start_[std::size_t(c) + 1] += start_[std::size_t(c)];
        // Grains in bin order with their wrapped Cartesian positions H (s - floor s) and radii.
        order_.resize(nn);
        wrapped_.resize(nn);
        rad_.resize(nn);
        fill_.assign(start_.begin(), start_.end() - 1);
        for (int p = 0; p < n; ++p) {
            const std::size_t slot = std::size_t(fill_[std::size_t(bin_of_[std::size_t(p)])]++);
            order_[slot] = p;
            if constexpr (Geometry::has_images)
                wrapped_[slot] = x.col(p) - box.cell() * floor_[std::size_t(p)].template cast<T>();
            else
                wrapped_[slot] = x.col(p);
            rad_[slot] = radius[p];
        }
        // The half stencil.
        std::vector<index_vec> stencil;
        {
            index_vec o = index_vec::Constant(-1);
            while (true) {
                int first = 0;
                while (first < D && o[first] == 0)
                    ++first;
                if (first < D && o[first] > 0)
                    stencil.push_back(o);
                int a = 0;
                for (; a < D; ++a) {
                    if (++o[a] <= 1)
                        break;
                    o[a] = -1;
                }
                if (a == D)
                    break;
            }
        }
        const T skin = skin_;
        auto pair_up = [&](int sp, int sq, const index_vec& m) {
            // m: image of bin of sq relative to the wrapped cell; n = m - floor_q + floor_p.
            const int p = order_[std::size_t(sp)], q = order_[std::size_t(sq)];
            if (!box.interacts(p, q))
                return;
            const index_vec nimg = m - floor_[std::size_t(q)] + floor_[std::size_t(p)];
            if (p < q)
                add(p, q, nimg);
            else
                add(q, p, index_vec(-nimg));
        };
        index_vec c = index_vec::Zero();
        for (int flat = 0; flat < total; ++flat) {
            const int b0 = start_[std::size_t(flat)], b1 = start_[std::size_t(flat) + 1];
            if (b0 < b1) {
                // Own bin: each pair once.
                for (int sp = b0; sp < b1; ++sp) {
                    const vec<D, T> wp = wrapped_[std::size_t(sp)];
                    const T rp = rad_[std::size_t(sp)] + skin;
                    for (int sq = sp + 1; sq < b1; ++sq) {
                        const T rc = rp + rad_[std::size_t(sq)];
                        if ((wrapped_[std::size_t(sq)] - wp).squaredNorm() < rc * rc)
                            pair_up(sp, sq, index_vec::Zero());
                    }
                }
                for (const index_vec& o : stencil) {
                    index_vec m = index_vec::Zero();
                    int nb = 0, stride = 1;
                    bool outside = false;
                    for (int a = 0; a < D; ++a) {
                        int cb = c[a] + o[a];
                        if (cb < 0) {
                            cb += bins[a];
                            m[a] = -1;
                        } else if (cb >= bins[a]) {
                            cb -= bins[a];
                            m[a] = 1;
                        }
                        nb += cb * stride;
                        stride *= bins[a];
                    }
                    if constexpr (!Geometry::has_images)
                        outside = !m.isZero(); // no bin beyond the bounding box
                    if (outside)
                        continue;
                    const int q0 = start_[std::size_t(nb)], q1 = start_[std::size_t(nb) + 1];
                    if (q0 == q1)
                        continue;
                    const vec<D, T> hm = box.cell() * m.template cast<T>();
                    for (int sp = b0; sp < b1; ++sp) {
                        const vec<D, T> wp = wrapped_[std::size_t(sp)] - hm;
                        const T rp = rad_[std::size_t(sp)] + skin;
                        for (int sq = q0; sq < q1; ++sq) {
                            const T rc = rp + rad_[std::size_t(sq)];
                            if ((wrapped_[std::size_t(sq)] - wp).squaredNorm() < rc * rc)
                                pair_up(sp, sq, m);
                        }
                    }
                }
            }
            for (int a = 0; a < D; ++a) { // next bin coordinates (flat = sum c_a stride_a)
                if (++c[a] < bins[a])
                    break;
                c[a] = 0;
            }
        }
    }

    T skin_;
    neighbour_method method_;
    long builds_ = 0;
    bool used_cells_ = false;
    bool finite_ = true;
    std::size_t n_direct_ = 0;
    Eigen::Matrix<T, D, Eigen::Dynamic> x_ref_;
    Eigen::Matrix<T, Eigen::Dynamic, 1> r_ref_;
    T rmax_ref_ = 0;
    mat<D, T> h_ref_ = mat<D, T>::Zero();   ///< cell of the last build
    mat<D, T> h_shift_ = mat<D, T>::Zero(); ///< cell the shifts were computed for
    // Build buffers, kept between builds so that a rebuild does not allocate once warm.
    std::vector<int> far_i_, far_j_;
    std::vector<index_vec> far_image_;
    std::vector<index_vec> floor_;
    std::vector<int> bin_of_, start_, fill_, order_;
    std::vector<vec<D, T>> wrapped_;
    std::vector<T> rad_;
};

} // namespace granvox
