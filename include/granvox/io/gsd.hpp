/// @file gsd.hpp  GSD files (HOOMD-blue's format, read by OVITO and python3-gsd): a periodic
/// packing as one frame of the HOOMD schema, and a frame of such a file read back.
///
/// The HOOMD schema stores positions and diameters as float32, centred in the box and wrapped
/// with image flags; granvox adds its own float64 state as logged quantities
/// (log/granvox/cell, log/particles/granvox/position and .../radius), which HOOMD and OVITO pass
/// over, so that a packing comes back bit for bit. A file whose float32 positions do not match
/// those logged values (edited since) is read from its float32 positions.
///
/// The file layer (GSD 2.0: a 256-byte header, an index of 32-byte entries, a list of chunk
/// names, the data) is written and read here by hand: Debian packages no C library of GSD.
#pragma once

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "granvox/io/error.hpp"
#include "granvox/io/foreign_frame.hpp"
#include "granvox/io/packing.hpp"

namespace granvox::io {

static_assert(std::endian::native == std::endian::little, "GSD files are little-endian");

namespace gsd {

inline constexpr std::uint64_t magic = 0x65DF65DF65DF65DFull;
enum type : std::uint8_t {
    uint8 = 1,
    uint32 = 3,
    uint64 = 4,
    int8 = 5,
    int32 = 7,
    float32 = 9,
    float64 = 10
};
inline std::size_t size_of(std::uint8_t t) {
    switch (t) {
    case 1:
    case 5:
        return 1;
    case 2:
    case 6:
        return 2;
    case 3:
    case 7:
    case 9:
        return 4;
    case 4:
    case 8:
    case 10:
        return 8;
    default:
        return 0;
    }
}

/// One chunk of a frame: N rows of M values of `type`, as raw little-endian bytes.
struct chunk {
    std::uint8_t type = 0;
    std::uint64_t N = 0;
    std::uint32_t M = 0;
    std::vector<unsigned char> bytes;

    template <class V>
    static chunk of(std::uint8_t t, std::uint64_t n, std::uint32_t m, const std::vector<V>& v) {
        chunk c{t, n, m, {}};
        c.bytes.resize(v.size() * sizeof(V));
        std::memcpy(c.bytes.data(), v.data(), c.bytes.size());
        return c;
    }
    /// The values as doubles (any numeric type).
    [[nodiscard]] std::vector<double> values() const {
        std::vector<double> out(std::size_t(N) * M);
        const unsigned char* p = bytes.data();
        for (std::size_t k = 0; k < out.size(); ++k) {
            const auto get = [&]<class V>(V) {
                V v;
                std::memcpy(&v, p + k * sizeof(V), sizeof(V));
                return double(v);
            };
            switch (type) {
            case 1:
                out[k] = get(std::uint8_t{});
                break;
            case 2:
                out[k] = get(std::uint16_t{});
                break;
            case 3:
                out[k] = get(std::uint32_t{});
                break;
            case 4:
                out[k] = get(std::uint64_t{});
                break;
            case 5:
                out[k] = get(std::int8_t{});
                break;
            case 6:
                out[k] = get(std::int16_t{});
                break;
            case 7:
                out[k] = get(std::int32_t{});
                break;
            case 8:
                out[k] = get(std::int64_t{});
                break;
            case 9:
                out[k] = get(float{});
                break;
            default:
                out[k] = get(double{});
                break;
            }
        }
        return out;
    }
};

/// Writes one frame of `chunks` (by name) as a GSD 2.0 file of `schema` (version major.minor).
inline void write_file(const std::string& path, const std::map<std::string, chunk>& chunks,
                       const std::string& schema, std::uint32_t schema_version) {
    const std::uint64_t index_entries = std::max<std::uint64_t>(128, chunks.size());
    std::string names;
    for (const auto& [name, c] : chunks) // sorted: ids follow the names' order
        names += name + '\0';
    const std::uint64_t name_blocks = std::max<std::uint64_t>(16, (names.size() + 63) / 64);
    const std::uint64_t index_at = 256, names_at = index_at + 32 * index_entries;
    std::uint64_t data_at = names_at + 64 * name_blocks;
    std::vector<unsigned char> out(data_at, 0);
    const auto put = [&](std::uint64_t at, const auto& v) {
        std::memcpy(out.data() + at, &v, sizeof v);
    };
    put(0, magic);
    put(8, index_at);
    put(16, index_entries);
    put(24, names_at);
    put(32, name_blocks);
    put(40, schema_version);
    put(44, std::uint32_t(2u << 16)); // GSD 2.0
    const std::string app = "granvox " + std::string(version_string);
    std::memcpy(out.data() + 48, app.data(), std::min<std::size_t>(app.size(), 63));
    std::memcpy(out.data() + 112, schema.data(), std::min<std::size_t>(schema.size(), 63));
    std::memcpy(out.data() + names_at, names.data(), names.size());
    std::uint16_t id = 0;
    for (const auto& [name, c] : chunks) {
        const std::uint64_t at = index_at + 32 * std::uint64_t(id);
        put(at, std::uint64_t(0)); // frame
        put(at + 8, c.N);
        put(at + 16, std::int64_t(data_at));
        put(at + 24, c.M);
        put(at + 28, id);
        out[at + 30] = c.type;
        out[at + 31] = 0;
        out.insert(out.end(), c.bytes.begin(), c.bytes.end());
        data_at += c.bytes.size();
        ++id;
    }
    std::ofstream f(path, std::ios::binary);
    if (!f)
        throw output_error(path, "cannot open for writing");
    f.write(reinterpret_cast<const char*>(out.data()), std::streamsize(out.size()));
    f.close();
    if (!f) {
        std::remove(path.c_str());
        throw output_error(path, "write failed (a full disk or a file size limit?)");
    }
}

/// The chunks of one frame of a GSD file (`frame` 0-based, -1 the last), where a chunk the
/// frame lacks is frame 0's (the HOOMD schema's rule), and the schema's name.
struct frame_data {
    std::map<std::string, chunk> chunks;
    std::string schema;
    std::uint64_t frames = 0;
};

inline frame_data read_file(const std::string& path, long frame = -1) {
    std::ifstream f(path, std::ios::binary);
    if (!f)
        throw input_error(path, "cannot open");
    const std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(f)),
                                           std::istreambuf_iterator<char>());
    const std::uint64_t size = bytes.size();
    // Every offset and length comes from the file: each is checked against its size without an
    // addition that could wrap.
    const auto inside = [&](std::uint64_t at, std::uint64_t length) {
        return at <= size && length <= size - at;
    };
    const auto get = [&]<class V>(std::uint64_t at, V) {
        if (!inside(at, sizeof(V)))
            throw input_error(path, "not a GSD file (an offset beyond its end)");
        V v;
        std::memcpy(&v, bytes.data() + at, sizeof(V));
        return v;
    };
    if (size < 256 || get(0, std::uint64_t{}) != magic)
        throw input_error(path, "not a GSD file (no GSD magic number)");
    const std::uint32_t version = get(44, std::uint32_t{});
    if ((version >> 16) != 2)
        throw input_error(path, "GSD file version " + std::to_string(version >> 16) + "." +
                                    std::to_string(version & 0xffff) + " (granvox reads 2.x)");
    const auto index_at = get(8, std::uint64_t{}), entries = get(16, std::uint64_t{});
    const auto names_at = get(24, std::uint64_t{}), blocks = get(32, std::uint64_t{});
    if (entries > size / 32 || !inside(index_at, 32 * entries))
        throw input_error(path, "a GSD index beyond the end of the file");
    if (blocks > size / 64 || !inside(names_at, 64 * blocks))
        throw input_error(path, "a GSD name list beyond the end of the file");
    frame_data out;
    {
        const char* s = reinterpret_cast<const char*>(bytes.data() + 112);
        out.schema.assign(s, strnlen(s, 64));
    }
    std::vector<std::string> names;
    {
        const char* s = reinterpret_cast<const char*>(bytes.data() + names_at);
        std::size_t k = 0;
        const auto n = std::size_t(64 * blocks);
        while (k < n && s[k] != '\0') {
            const std::size_t len = strnlen(s + k, n - k);
            names.emplace_back(s + k, len);
            k += len + 1;
        }
    }
    struct entry {
        std::uint64_t frame, N;
        std::int64_t location;
        std::uint32_t M;
        std::uint16_t id;
        std::uint8_t type;
    };
    std::vector<entry> index;
    for (std::uint64_t k = 0; k < entries; ++k) {
        const std::uint64_t at = index_at + 32 * k;
        const entry e{get(at, std::uint64_t{}),      get(at + 8, std::uint64_t{}),
                      get(at + 16, std::int64_t{}),  get(at + 24, std::uint32_t{}),
                      get(at + 28, std::uint16_t{}), get(at + 30, std::uint8_t{})};
        if (e.location == 0)
            break;
        if (e.frame >= size) // more frames than bytes: not a frame number
            throw input_error(path, "a GSD index entry with a bad frame number");
        index.push_back(e);
        out.frames = std::max(out.frames, e.frame + 1);
    }
    if (out.frames == 0)
        throw input_error(path, "a GSD file with no frame");
    if (frame >= long(out.frames))
        throw input_error(path, "has " + std::to_string(out.frames) + " frames, {frame} " +
                                    std::to_string(frame) + " was asked for");
    const std::uint64_t want = frame < 0 ? out.frames - 1 : std::uint64_t(frame);
    for (const std::uint64_t fr : {std::uint64_t(0), want})
        for (const entry& e : index) {
            if (e.frame != fr)
                continue;
            const std::uint64_t width = size_of(e.type);
            if (e.id >= names.size() || width == 0)
                throw input_error(path, "a GSD index entry with a bad name id or type");
            const std::string& name = names[e.id];
            if (e.M != 0 && e.N > size / (std::uint64_t(e.M) * width))
                throw input_error(path, "GSD chunk '" + name + "' larger than the file");
            const std::uint64_t length = e.N * e.M * width;
            if (e.location < 0 || !inside(std::uint64_t(e.location), length))
                throw input_error(path, "GSD chunk '" + name + "' beyond the end of the file");
            chunk c{e.type, e.N, e.M, {}};
            const auto begin = bytes.begin() + std::ptrdiff_t(e.location);
            c.bytes.assign(begin, begin + std::ptrdiff_t(length));
            out.chunks[name] = std::move(c);
        }
    return out;
}

} // namespace gsd

/// A packing as HOOMD's schema holds it: the box [Lx, Ly, Lz, xy, xz, yz] (tilts as fractions;
/// 2D Lz = 0), positions centred in the box (fractional coordinates in [-1/2, 1/2) in the float32
/// box, as HOOMD checks them) with their image flags, diameters and types by grain size. The one
/// construction write_gsd writes and record_of compares a file's frame with.
struct hoomd_frame {
    std::vector<float> box, position, diameter;
    std::vector<std::int32_t> image;
    std::vector<std::uint32_t> type_id;
    std::vector<std::int8_t> types;
    std::uint32_t type_width = 1;
};

template <int D>
std::optional<hoomd_frame> hoomd_frame_of(const packing_record<D, double>& p) {
    const upright_cell<D> up(p.cell);
    const grain_sizes sizes(p.radius);
    const auto n = std::size_t(p.radius.size());
    const mat<D, double>& R = up.R;
    // float32 holds what it must, and an image an int32: else there is no HOOMD frame
    constexpr double float_max = 1e38, image_max = 2e9;
    const auto fits = [&](double v) { return std::isfinite(v) && std::abs(v) < float_max; };
    for (int a = 0; a < D; ++a)
        for (int b = 0; b < D; ++b)
            if (!fits(R(a, b)) || !fits(R(a, b) / R(b, b)))
                return std::nullopt;
    hoomd_frame h;
    h.box = {float(R(0, 0)),
             float(R(1, 1)),
             D == 3 ? float(R(D - 1, D - 1)) : 0.f,
             float(R(0, 1) / R(1, 1)),
             D == 3 ? float(R(0, D - 1) / R(D - 1, D - 1)) : 0.f,
             D == 3 ? float(R(1, D - 1) / R(D - 1, D - 1)) : 0.f};
    // The float32 box as HOOMD rebuilds it: a = (Lx, 0, 0), b = (xy Ly, Ly, 0), c = (xz Lz, yz
    // Lz, Lz).
    mat<D, double> B = mat<D, double>::Zero();
    B(0, 0) = double(h.box[0]);
    B(1, 1) = double(h.box[1]);
    B(0, 1) = double(h.box[3]) * double(h.box[1]);
    if constexpr (D == 3) {
        B(2, 2) = double(h.box[2]);
        B(0, 2) = double(h.box[4]) * double(h.box[2]);
        B(1, 2) = double(h.box[5]) * double(h.box[2]);
    }
    const mat<D, double> Binv = B.inverse();
    h.position.assign(3 * n, 0.f);
    h.image.assign(3 * n, 0);
    h.diameter.resize(n);
    h.type_id.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
        const vec<D, double> y = up(p.positions.col(Eigen::Index(k)));
        vec<D, double> m = ((R.inverse() * y).array() + 0.5).floor().matrix();
        if (!m.allFinite() || m.cwiseAbs().maxCoeff() > image_max)
            return std::nullopt;
        Eigen::Matrix<float, D, 1> w;
        for (int pass = 0; pass < 3; ++pass) { // a grain rounded onto a face goes one image on
            const vec<D, double> wd = y - R * m;
            for (int a = 0; a < D; ++a)
                if (!fits(wd[a]) || std::abs(m[a]) > image_max)
                    return std::nullopt;
            w = wd.template cast<float>();
            const vec<D, double> s = Binv * w.template cast<double>();
            bool in = true;
            for (int a = 0; a < D; ++a) {
                if (s[a] >= 0.5) {
                    m[a] += 1;
                    in = false;
                } else if (s[a] < -0.5) {
                    m[a] -= 1;
                    in = false;
                }
            }
            if (in)
                break;
        }
        for (int a = 0; a < D; ++a) {
            h.position[3 * k + std::size_t(a)] = w[a];
            h.image[3 * k + std::size_t(a)] = std::int32_t(m[a]);
        }
        if (!fits(2 * p.radius[Eigen::Index(k)]))
            return std::nullopt;
        h.diameter[k] = float(2 * p.radius[Eigen::Index(k)]);
        h.type_id[k] = std::uint32_t(sizes.type[k]);
    }
    for (std::size_t t = 0; t < sizes.radii.size(); ++t)
        h.type_width = std::max(h.type_width, std::uint32_t(sizes.name(int(t)).size() + 1));
    h.types.assign(sizes.radii.size() * h.type_width, 0);
    for (std::size_t t = 0; t < sizes.radii.size(); ++t) {
        const std::string name = sizes.name(int(t));
        std::memcpy(h.types.data() + t * h.type_width, name.data(), name.size());
    }
    return h;
}

/// Writes periodic packing `p` as one frame of the HOOMD schema (hoomd_frame_of) with granvox's
/// exact state logged beside it.
template <int D>
void write_gsd(const std::string& path, const packing_record<D, double>& p) {
    require_periodic(p, path, "a GSD file");
    const std::optional<hoomd_frame> frame = hoomd_frame_of(p);
    if (!frame)
        throw output_error(path, "the packing does not fit HOOMD's frame (float32 box and "
                                 "positions, int32 images)");
    const hoomd_frame& h = *frame;
    const auto n = std::size_t(p.radius.size());
    std::vector<double> exact_pos(3 * n, 0.0), exact_r(n), cell(9, 0.0);
    for (std::size_t k = 0; k < n; ++k) {
        for (int a = 0; a < D; ++a)
            exact_pos[3 * k + std::size_t(a)] = p.positions(a, Eigen::Index(k));
        exact_r[k] = p.radius[Eigen::Index(k)];
    }
    for (int a = 0; a < D; ++a)
        for (int b = 0; b < D; ++b)
            cell[std::size_t(3 * a + b)] = p.cell(a, b); // row-major: vectors as columns
    using gsd::chunk;
    std::map<std::string, chunk> c;
    c["configuration/box"] = chunk::of(gsd::float32, 6, 1, h.box);
    c["configuration/dimensions"] = chunk::of(gsd::uint8, 1, 1, std::vector<std::uint8_t>{D});
    c["configuration/step"] = chunk::of(gsd::uint64, 1, 1, std::vector<std::uint64_t>{0});
    c["particles/N"] = chunk::of(gsd::uint32, 1, 1, std::vector<std::uint32_t>{std::uint32_t(n)});
    c["particles/position"] = chunk::of(gsd::float32, n, 3, h.position);
    c["particles/image"] = chunk::of(gsd::int32, n, 3, h.image);
    c["particles/diameter"] = chunk::of(gsd::float32, n, 1, h.diameter);
    c["particles/typeid"] = chunk::of(gsd::uint32, n, 1, h.type_id);
    c["particles/types"] =
        chunk::of(gsd::int8, h.types.size() / h.type_width, h.type_width, h.types);
    c["log/granvox/cell"] = chunk::of(gsd::float64, 3, 3, cell);
    c["log/particles/granvox/position"] = chunk::of(gsd::float64, n, 3, exact_pos);
    c["log/particles/granvox/radius"] = chunk::of(gsd::float64, n, 1, exact_r);
    gsd::write_file(path, c, "hoomd", (1u << 16) | 4u);
}

/// The dimension (configuration/dimensions, else 2 when Lz = 0) and the frame of GSD file `path`.
struct gsd_frame {
    int dim = 3;
    gsd::frame_data data;
};

namespace detail {

/// The values of chunk `name` of frame f: `count` of them unless 0 (then any), integers when
/// `integral`; input_error otherwise.
inline std::vector<double> gsd_values(const gsd::frame_data& f, const std::string& path,
                                      const std::string& name, std::size_t count,
                                      bool integral = false) {
    const auto k = f.chunks.find(name);
    if (k == f.chunks.end())
        throw input_error(path, "no GSD chunk '" + name + "'");
    if (integral && (k->second.type == gsd::float32 || k->second.type == gsd::float64))
        throw input_error(path, "GSD chunk '" + name + "' must hold integers");
    auto v = k->second.values();
    if ((count != 0 && v.size() != count) || v.empty())
        throw input_error(path, "GSD chunk '" + name + "' holds " + std::to_string(v.size()) +
                                    " values" +
                                    (count ? ", not " + std::to_string(count) : std::string()));
    return v;
}

} // namespace detail

inline gsd_frame read_gsd_frame(const std::string& path, long frame = -1) {
    gsd_frame f;
    f.data = gsd::read_file(path, frame);
    if (f.data.schema != "hoomd")
        throw input_error(path, "GSD schema '" + f.data.schema + "' (granvox reads 'hoomd')");
    if (f.data.chunks.count("configuration/dimensions"))
        f.dim = int(detail::gsd_values(f.data, path, "configuration/dimensions", 1, true)[0]);
    else if (f.data.chunks.count("configuration/box"))
        f.dim = detail::gsd_values(f.data, path, "configuration/box", 6)[2] == 0 ? 2 : 3;
    if (f.dim != 2 && f.dim != 3)
        throw input_error(path, "configuration/dimensions is " + std::to_string(f.dim));
    return f;
}

/// The packing of a GSD frame as a record of dimension D: granvox's logged state where the file's
/// HOOMD frame is exactly what write_gsd makes of it (hoomd_frame_of: the file was not edited
/// since), else the HOOMD frame's float32 positions, images, box and diameters (diameter 1 where
/// the file has none, as HOOMD's default). The potential is `potential` (imported_potential).
template <int D>
packing_record<D, double> record_of(const gsd_frame& f, const std::string& path,
                                    const std::string& potential = "") {
    require_dimension(f.dim, D, path);
    const auto& c = f.data.chunks;
    const double count = detail::gsd_values(f.data, path, "particles/N", 1, true)[0];
    if (!(count >= 1 && count <= double(std::numeric_limits<std::uint32_t>::max())))
        throw input_error(path, "particles/N must be at least 1");
    const auto n = Eigen::Index(count);
    const auto box = detail::gsd_values(f.data, path, "configuration/box", 6);
    const auto pos = detail::gsd_values(f.data, path, "particles/position", std::size_t(3 * n));
    const auto column = [&](const std::string& name, std::size_t width, double fill) {
        if (c.count(name))
            return detail::gsd_values(f.data, path, name, std::size_t(n) * width, width == 3);
        return std::vector<double>(std::size_t(n) * width, fill);
    };
    const auto image = column("particles/image", 3, 0.0);
    const auto diameter = column("particles/diameter", 1, 1.0);
    Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
    H(0, 0) = box[0];
    H(1, 1) = box[1];
    H(2, 2) = D == 3 ? box[2] : 1.0;
    H(0, 1) = box[3] * box[1];
    if constexpr (D == 3) {
        H(0, 2) = box[4] * box[2];
        H(1, 2) = box[5] * box[2];
    }
    Eigen::Matrix<double, D, Eigen::Dynamic> x(D, n);
    Eigen::VectorXd r(n);
    for (Eigen::Index k = 0; k < n; ++k) {
        Eigen::Vector3d y(pos[std::size_t(3 * k)], pos[std::size_t(3 * k + 1)],
                          pos[std::size_t(3 * k + 2)]);
        for (int a = 0; a < 3; ++a)
            if (const double m = image[std::size_t(3 * k + a)]; m != 0)
                y += m * H.col(a);
        if (D == 2 && y[2] != 0)
            throw input_error(path, "a 2D frame with z != 0 (particle " + std::to_string(k) + ")");
        x.col(k) = y.head<D>();
        r[k] = diameter[std::size_t(k)] / 2;
    }
    const mat<D, double> cell = H.topLeftCorner<D, D>();
    const auto named = imported_potential("", potential, path);
    if (c.count("log/particles/granvox/position") && c.count("log/particles/granvox/radius") &&
        c.count("log/granvox/cell")) {
        const auto xp =
            detail::gsd_values(f.data, path, "log/particles/granvox/position", std::size_t(3 * n));
        const auto rp =
            detail::gsd_values(f.data, path, "log/particles/granvox/radius", std::size_t(n));
        const auto hp = detail::gsd_values(f.data, path, "log/granvox/cell", 9);
        Eigen::Matrix<double, D, Eigen::Dynamic> ex(D, n);
        Eigen::VectorXd er(n);
        mat<D, double> eh;
        for (int a = 0; a < D; ++a)
            for (int b = 0; b < D; ++b)
                eh(a, b) = hp[std::size_t(3 * a + b)];
        for (Eigen::Index k = 0; k < n; ++k) {
            for (int a = 0; a < D; ++a)
                ex(a, k) = xp[std::size_t(3 * k + a)];
            er[k] = rp[std::size_t(k)];
        }
        // The logged state is this frame's when it is a packing and makes exactly this HOOMD
        // frame; else the frame's own float32 state is read.
        std::optional<packing_record<D, double>> exact;
        try {
            exact = imported_record<D>(ex, er, eh, "gsd", path, named);
        } catch (const input_error&) {
        }
        const std::optional<hoomd_frame> h =
            exact ? hoomd_frame_of(*exact) : std::optional<hoomd_frame>();
        const auto same = [&](const std::string& name, const auto& values) {
            const auto v = c.at(name).values();
            if (v.size() != values.size())
                return false;
            for (std::size_t k = 0; k < v.size(); ++k)
                if (v[k] != double(values[k]))
                    return false;
            return true;
        };
        if (h && same("configuration/box", h->box) && same("particles/position", h->position) &&
            (!c.count("particles/image") || same("particles/image", h->image)) &&
            (!c.count("particles/diameter") || same("particles/diameter", h->diameter)))
            return *exact;
    }
    return imported_record<D>(std::move(x), std::move(r), cell, "gsd", path, named);
}

} // namespace granvox::io
