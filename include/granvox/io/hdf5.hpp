/// @file hdf5.hpp  A small hand-written RAII layer over the HDF5 1.10 C API: files, groups,
/// datasets, attributes (HighFive is not in Debian 12).
#pragma once

#include "granvox/io/error.hpp"

#include <Eigen/Core>
#include <hdf5.h>

#include <algorithm>
#include <atomic>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <new>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

// HDF5's checksum of its metadata (Jenkins' lookup3), exported by the library but declared in
// its private headers only: h5_file::image() needs it to repair a superblock.
extern "C" std::uint32_t H5_checksum_metadata(const void* data, std::size_t len,
                                              std::uint32_t initval);

namespace granvox::io {

/// Element types a dataset can hold; each is stored as its native HDF5 type (long double as
/// H5T_NATIVE_LDOUBLE), so a write followed by a read on the same platform is bit-for-bit exact.
template <class T>
concept h5_element =
    std::is_same_v<T, double> || std::is_same_v<T, long double> || std::is_same_v<T, float> ||
    std::is_same_v<T, std::int32_t> || std::is_same_v<T, std::int64_t> ||
    std::is_same_v<T, std::uint8_t> || std::is_same_v<T, std::uint64_t>;

/// An Eigen dense matrix or expression (a class first, so that no Eigen::DenseBase<T> of a
/// non-class T is ever instantiated).
template <class T>
concept eigen_dense = std::is_class_v<T> && std::derived_from<T, Eigen::DenseBase<T>>;

/// How h5_file opens its file.
enum class file_mode {
    create,           ///< create, truncating an existing file
    read_only,        ///< open an existing file for reading
    read_write,       ///< open an existing file for reading and writing
    create_in_memory, ///< create in memory (HDF5's core driver: nothing reaches the disk; the
                      ///< bytes of the file come from h5_file::image())
};

/// Storage options of a written dataset.
///
/// Every dataset with elements and a rank of at least 1 is stored chunked with the Fletcher-32
/// checksum filter, so that a damaged file is refused on reading ("data error detected by
/// Fletcher32 checksum") instead of read as numbers; the metadata carry checksums of their own
/// (h5_file creates files in the HDF5 1.10 format). deflate_level 0 stores the data
/// uncompressed; 1..9 byte-shuffles and gzip-compresses it (lossless). Compression is skipped
/// for scalars and for datasets with no elements. chunk is the chunk shape (same rank as the data,
/// each entry in 1..extent); empty chooses one of at most 1 MiB that keeps trailing dimensions
/// whole where possible. Prefer write_options::deflate(...) to designated initializers, on which
/// g++ 12 -Wextra warns about the omitted member.
struct write_options {
    int deflate_level = 0;          ///< 0 (none) or 1..9
    std::vector<std::size_t> chunk; ///< chunk shape, or empty for automatic

    /// Options for gzip level `level` (1..9) with the given chunk shape (empty: automatic).
    [[nodiscard]] static write_options deflate(int level = 6,
                                               std::vector<std::size_t> chunk_shape = {}) {
        write_options options;
        options.deflate_level = level;
        options.chunk = std::move(chunk_shape);
        return options;
    }
};

/// A dataset's contents: elements in row-major (C) order and the shape ([] for a scalar).
/// Invariant: data.size() is the product of shape (1 for a scalar).
template <h5_element T>
struct h5_array {
    std::vector<T> data;            ///< elements, last index fastest
    std::vector<std::size_t> shape; ///< extent of each dimension
};

namespace detail {

/// Value of H5S_ALL (the header spells it with a C cast).
inline constexpr hid_t h5s_all = 0;
/// Value of H5T_VARIABLE (the header spells it with a C cast).
inline constexpr std::size_t h5t_variable = std::numeric_limits<std::size_t>::max();

/// While alive, HDF5 prints no error stack; suffix() gives the most specific recorded error.
/// The previous automatic handler is restored and the stack cleared on destruction. Not thread-safe
/// (neither is serial HDF5).
class error_scope {
  public:
    error_scope() noexcept {
        H5Eget_auto2(H5E_DEFAULT, &func_, &data_);
        H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    }
    error_scope(const error_scope&) = delete;
    error_scope& operator=(const error_scope&) = delete;
    ~error_scope() {
        H5Eclear2(H5E_DEFAULT);
        H5Eset_auto2(H5E_DEFAULT, func_, data_);
    }

    /// " (HDF5: <most specific description>)", or "" when HDF5 recorded nothing.
    [[nodiscard]] std::string suffix() const {
        std::string text;
        H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, &first_description, &text);
        H5Eclear2(H5E_DEFAULT);
        return text.empty() ? text : " (HDF5: " + text + ")";
    }

  private:
    static herr_t first_description(unsigned n, const H5E_error2_t* error, void* client) noexcept {
        if (n == 0 && error != nullptr && error->desc != nullptr) {
            *static_cast<std::string*>(client) = error->desc;
        }
        return 0;
    }

    H5E_auto2_t func_ = nullptr;
    void* data_ = nullptr;
};

/// Keeps HDF5's current error stack across the calls made while it lives: takes a copy (which
/// clears the current stack) and puts it back on destruction.
class error_stack_kept {
  public:
    error_stack_kept() noexcept : stack_(H5Eget_current_stack()) {}
    error_stack_kept(const error_stack_kept&) = delete;
    error_stack_kept& operator=(const error_stack_kept&) = delete;
    ~error_stack_kept() {
        if (stack_ >= 0) {
            H5Eset_current_stack(stack_); // also closes the copy
        }
    }

  private:
    hid_t stack_;
};

/// Set once an HDF5 file failed to close (a file whose writes the disk refused). After a write
/// the disk refused, HDF5 1.10's clean-up at exit (H5_term_library, an atexit handler) crashes
/// (SIGSEGV in H5F__close_cb), whatever is closed or kept open before: measured on the C API with
/// chunked datasets, in every order of closing, flushing first, or never closing the file.
/// Writers in a process that goes on therefore build files in memory (file_mode::
/// create_in_memory, io/atomic_write.hpp); a program that met a failure on disk anyway ends
/// without that clean-up (std::_Exit; cli/main.cpp).
inline std::atomic<bool>& failed_close_seen() noexcept {
    static std::atomic<bool> seen{false};
    return seen;
}

/// Owner of one HDF5 identifier and the function that closes it; move-only.
class handle {
  public:
    using closer = herr_t (*)(hid_t);

    handle() noexcept = default;
    handle(hid_t id, closer close) noexcept : id_(id), close_(close) {}
    handle(const handle&) = delete;
    handle& operator=(const handle&) = delete;
    handle(handle&& other) noexcept
        : id_(std::exchange(other.id_, H5I_INVALID_HID)), close_(other.close_) {}
    handle& operator=(handle&& other) noexcept {
        if (this != &other) {
            reset();
            id_ = std::exchange(other.id_, H5I_INVALID_HID);
            close_ = other.close_;
        }
        return *this;
    }
    ~handle() { reset(); }

    /// The identifier (H5I_INVALID_HID when empty).
    [[nodiscard]] hid_t get() const noexcept { return id_; }
    /// Whether an identifier is held.
    [[nodiscard]] bool valid() const noexcept { return id_ >= 0; }
    /// Closes the identifier now, ignoring errors; returns the close status (0 when empty).
    herr_t reset() noexcept {
        herr_t status = 0;
        if (id_ >= 0 && close_ != nullptr) {
            const error_scope scope;
            status = close_(id_);
            if (status < 0 && close_ == &H5Fclose)
                failed_close_seen() = true;
        }
        id_ = H5I_INVALID_HID;
        return status;
    }

  private:
    hid_t id_ = H5I_INVALID_HID;
    closer close_ = nullptr;
};

/// The native HDF5 type of T.
template <h5_element T>
hid_t native_type() noexcept {
    if constexpr (std::is_same_v<T, double>) {
        return H5T_NATIVE_DOUBLE;
    } else if constexpr (std::is_same_v<T, long double>) {
        return H5T_NATIVE_LDOUBLE;
    } else if constexpr (std::is_same_v<T, float>) {
        return H5T_NATIVE_FLOAT;
    } else if constexpr (std::is_same_v<T, std::int32_t>) {
        return H5T_NATIVE_INT32;
    } else if constexpr (std::is_same_v<T, std::int64_t>) {
        return H5T_NATIVE_INT64;
    } else if constexpr (std::is_same_v<T, std::uint8_t>) {
        return H5T_NATIVE_UINT8;
    } else {
        return H5T_NATIVE_UINT64;
    }
}

/// The name of T in messages: "float64", "int32", "uint8", ... (long double is "float128" on
/// x86-64).
template <h5_element T>
std::string element_name() {
    if constexpr (std::is_floating_point_v<T>) {
        return "float" + std::to_string(8 * sizeof(T));
    } else {
        return (std::is_signed_v<T> ? "int" : "uint") + std::to_string(8 * sizeof(T));
    }
}

/// The name of a stored HDF5 type in messages, spelled like element_name.
inline std::string describe_type(hid_t type) {
    const H5T_class_t cls = H5Tget_class(type);
    const std::size_t bits = 8 * H5Tget_size(type);
    switch (cls) {
    case H5T_FLOAT:
        return "float" + std::to_string(bits);
    case H5T_INTEGER:
        return (H5Tget_sign(type) == H5T_SGN_2 ? "int" : "uint") + std::to_string(bits);
    case H5T_STRING:
        return "string";
    case H5T_COMPOUND:
        return "compound";
    case H5T_ENUM:
        return "enum";
    case H5T_ARRAY:
        return "array";
    case H5T_VLEN:
        return "vlen";
    case H5T_BITFIELD:
        return "bitfield";
    case H5T_OPAQUE:
        return "opaque";
    case H5T_REFERENCE:
        return "reference";
    case H5T_TIME:
        return "time";
    default:
        return "unknown type";
    }
}

/// Whether a stored type reads into T without loss: same class (float or integer), same signedness
/// for integers, and a stored size no larger than sizeof(T) (float32 -> float64 is allowed, the
/// reverse is not).
template <h5_element T>
bool type_reads_as(hid_t type) {
    const H5T_class_t cls = H5Tget_class(type);
    const std::size_t size = H5Tget_size(type);
    if constexpr (std::is_floating_point_v<T>) {
        return cls == H5T_FLOAT && size <= sizeof(T);
    } else {
        return cls == H5T_INTEGER && (H5Tget_sign(type) == H5T_SGN_2) == std::is_signed_v<T> &&
               size <= sizeof(T);
    }
}

/// "[3,4]", and "[]" for a scalar.
inline std::string format_shape(const std::vector<std::size_t>& shape) {
    std::string text = "[";
    for (std::size_t i = 0; i < shape.size(); ++i) {
        text += (i == 0 ? "" : ",") + std::to_string(shape[i]);
    }
    return text + "]";
}

/// A name string read through HDF5's "call with no buffer for the length" convention.
template <class Get>
std::string read_name(Get&& get) {
    // Names go into error messages, often as an argument beside error_scope::suffix(), whose
    // order of evaluation is unspecified: keep HDF5's error stack (which every API call clears
    // on entry) for the suffix, whichever runs first.
    const error_stack_kept kept;
    const ssize_t length = get(nullptr, 0);
    if (length <= 0) {
        return {};
    }
    std::string name(static_cast<std::size_t>(length) + 1, '\0');
    get(name.data(), name.size());
    name.resize(static_cast<std::size_t>(length));
    return name;
}

/// The file name an object belongs to.
inline std::string file_name_of(hid_t id) {
    return read_name(
        [id](char* buffer, std::size_t size) { return H5Fget_name(id, buffer, size); });
}

/// The path of an object inside its file, without the leading '/' ("/" for the root group).
inline std::string object_path_of(hid_t id) {
    std::string path =
        read_name([id](char* buffer, std::size_t size) { return H5Iget_name(id, buffer, size); });
    if (path.size() > 1 && path.front() == '/') {
        path.erase(0, 1);
    }
    return path.empty() ? "/" : path;
}

/// "dataset 'x'", "group 'a/b'" or "root group" for messages.
inline std::string describe_object(hid_t id) {
    const error_stack_kept kept; // as in read_name
    const H5I_type_t kind = H5Iget_type(id);
    const std::string path = object_path_of(id);
    if (kind == H5I_FILE || path == "/") {
        return "root group";
    }
    return (kind == H5I_DATASET ? "dataset '" : "group '") + path + "'";
}

/// A child path of `location` for messages ("x" under the root, "g/x" under group g, "a/x" for
/// "/a/x").
inline std::string child_path(hid_t location, std::string_view path) {
    const bool absolute = !path.empty() && path.front() == '/';
    while (!path.empty() && path.front() == '/') {
        path.remove_prefix(1);
    }
    const std::string base = object_path_of(location);
    return absolute || base == "/" ? std::string(path) : base + "/" + std::string(path);
}

/// Whether `path` names an existing object below `location`; checks each component in turn, so
/// missing intermediate groups give false rather than an HDF5 error.
/// Whether the object at `path` is there: absent, present, or named by a link but unreadable
/// (a damaged file: HDF5 reports a failed checksum; its error stays on the stack for the message).
enum class path_state { absent, present, unreadable };

inline path_state state_of(hid_t location, std::string_view path) {
    if (path.empty() || path == "." || path == "/") {
        return path_state::present;
    }
    std::string prefix = path.front() == '/' ? "/" : "";
    std::size_t pos = 0;
    while (pos < path.size()) {
        const std::size_t slash = path.find('/', pos);
        const std::size_t end = slash == std::string_view::npos ? path.size() : slash;
        if (end > pos) {
            if (!prefix.empty() && prefix.back() != '/') {
                prefix += '/';
            }
            prefix += path.substr(pos, end - pos);
            const htri_t link = H5Lexists(location, prefix.c_str(), H5P_DEFAULT);
            if (link < 0) {
                return path_state::unreadable;
            }
            if (link == 0) {
                return path_state::absent;
            }
        }
        pos = end + 1;
    }
    const htri_t object = H5Oexists_by_name(location, prefix.c_str(), H5P_DEFAULT);
    return object < 0 ? path_state::unreadable
                      : (object > 0 ? path_state::present : path_state::absent);
}

inline bool path_exists(hid_t location, std::string_view path) {
    return state_of(location, path) == path_state::present;
}

/// The HDF5 kind (H5I_GROUP, H5I_DATASET, ...) of the object at `path`; H5I_BADID when absent,
/// H5I_UNINIT when it is there but cannot be read (a damaged file).
inline H5I_type_t kind_at(hid_t location, std::string_view path) {
    const path_state state = state_of(location, path);
    if (state != path_state::present) {
        return state == path_state::absent ? H5I_BADID : H5I_UNINIT;
    }
    const std::string p(path);
    const handle object(H5Oopen(location, p.c_str(), H5P_DEFAULT), &H5Oclose);
    return object.valid() ? H5Iget_type(object.get()) : H5I_UNINIT;
}

/// A link-creation property list that creates missing intermediate groups.
inline handle intermediate_groups_lcpl() {
    handle lcpl(H5Pcreate(H5P_LINK_CREATE), &H5Pclose);
    if (lcpl.valid()) {
        H5Pset_create_intermediate_group(lcpl.get(), 1);
    }
    return lcpl;
}

/// Product of a shape, or throw std::length_error on overflow.
inline std::size_t element_count(const std::vector<std::size_t>& shape) {
    std::size_t count = 1;
    for (const std::size_t extent : shape) {
        if (extent != 0 && count > std::numeric_limits<std::size_t>::max() / extent) {
            throw std::length_error("granvox::io: dataset shape overflows size_t");
        }
        count *= extent;
    }
    return count;
}

/// The shape of a dataspace; scalar spaces give [].
inline std::vector<std::size_t> space_shape(hid_t space) {
    const int rank = H5Sget_simple_extent_ndims(space);
    if (rank <= 0) {
        return {};
    }
    std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
    H5Sget_simple_extent_dims(space, dims.data(), nullptr);
    std::vector<std::size_t> shape(dims.size());
    std::transform(dims.begin(), dims.end(), shape.begin(),
                   [](hsize_t d) { return static_cast<std::size_t>(d); });
    return shape;
}

/// A dataspace of the given shape (scalar for []).
inline handle make_space(const std::vector<std::size_t>& shape) {
    if (shape.empty()) {
        return handle(H5Screate(H5S_SCALAR), &H5Sclose);
    }
    std::vector<hsize_t> dims(shape.begin(), shape.end());
    return handle(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), &H5Sclose);
}

/// Automatic chunk shape: the whole dataset, leading dimensions halved until a chunk is <= 1 MiB.
inline std::vector<std::size_t> auto_chunk(const std::vector<std::size_t>& shape,
                                           std::size_t element_size) {
    constexpr std::size_t target_bytes = std::size_t{1} << 20;
    std::vector<std::size_t> chunk = shape;
    std::size_t dim = 0;
    while (dim < chunk.size() && element_count(chunk) * element_size > target_bytes) {
        if (chunk[dim] > 1) {
            chunk[dim] = (chunk[dim] + 1) / 2;
        } else {
            ++dim;
        }
    }
    return chunk;
}

} // namespace detail

/// Common part of files, groups and datasets: the identifier, names for messages, and attributes.
///
/// Invariant: a default-constructed or moved-from object holds no identifier (valid() is false) and
/// its members other than valid() must not be called. Attribute names are single link names, not
/// paths. A failed read throws input_error, a failed write output_error, both naming the file and
/// object.
class h5_object {
  public:
    /// Whether an HDF5 object is held.
    [[nodiscard]] bool valid() const noexcept { return id_.valid(); }
    /// The raw HDF5 identifier, for calls this layer does not wrap (ownership stays here).
    [[nodiscard]] hid_t id() const noexcept { return id_.get(); }
    /// The name of the file the object is in.
    [[nodiscard]] std::string file_name() const { return detail::file_name_of(id()); }
    /// The object's path in its file, without leading '/' ("/" for the root group).
    [[nodiscard]] std::string path() const { return detail::object_path_of(id()); }

    /// Whether the object has an attribute called `name`.
    [[nodiscard]] bool has_attribute(std::string_view name) const {
        const detail::error_scope scope;
        const std::string n(name);
        return H5Aexists(id(), n.c_str()) > 0;
    }

    /// Names of the attributes of this object, in creation-independent (name) order.
    [[nodiscard]] std::vector<std::string> attribute_names() const {
        const detail::error_scope scope;
        std::vector<std::string> names;
        auto visit = [](hid_t, const char* attr_name, const H5A_info_t*, void* data) -> herr_t {
            static_cast<std::vector<std::string>*>(data)->emplace_back(attr_name);
            return 0;
        };
        hsize_t idx = 0;
        if (H5Aiterate2(id(), H5_INDEX_NAME, H5_ITER_INC, &idx, visit, &names) < 0) {
            throw input_error(file_name(), detail::describe_object(id()) +
                                               ": cannot list attributes" + scope.suffix());
        }
        return names;
    }

    /// Stores a scalar float64 attribute, replacing any attribute of that name.
    void set_attribute(std::string_view name, double value) {
        write_attribute(name, detail::native_type<double>(), {}, &value);
    }

    /// Stores a scalar int64 attribute, replacing any attribute of that name.
    /// Throws output_error when an unsigned value exceeds INT64_MAX.
    template <std::integral I>
    requires(!std::is_same_v<I, bool>) void set_attribute(std::string_view name, I value) {
        if constexpr (std::is_unsigned_v<I>) {
            if (static_cast<std::uintmax_t>(value) >
                static_cast<std::uintmax_t>(std::numeric_limits<std::int64_t>::max())) {
                throw output_error(file_name(), attribute_place(name) + " " +
                                                    std::to_string(value) +
                                                    " does not fit in int64");
            }
        }
        const auto stored = static_cast<std::int64_t>(value);
        write_attribute(name, detail::native_type<std::int64_t>(), {}, &stored);
    }

    /// Stores a scalar fixed-length UTF-8 string attribute, replacing any attribute of that name.
    /// Throws std::invalid_argument when `value` contains a NUL character.
    void set_attribute(std::string_view name, std::string_view value) {
        if (value.find('\0') != std::string_view::npos) {
            throw std::invalid_argument(
                "granvox::io: HDF5 string attribute values cannot contain NUL");
        }
        const detail::error_scope scope;
        const detail::handle type(H5Tcopy(H5T_C_S1), &H5Tclose);
        if (!type.valid() || H5Tset_size(type.get(), value.size() + 1) < 0 ||
            H5Tset_strpad(type.get(), H5T_STR_NULLTERM) < 0 ||
            H5Tset_cset(type.get(), H5T_CSET_UTF8) < 0) {
            throw output_error(file_name(), attribute_place(name) + ": cannot make string type" +
                                                scope.suffix());
        }
        const std::string text(value);
        write_attribute(name, type.get(), {}, text.c_str());
    }

    /// Stores a string attribute (disambiguates string literals).
    void set_attribute(std::string_view name, const char* value) {
        set_attribute(name, std::string_view(value));
    }

    /// Stores a 1D float64 array attribute (shape [values.size()]), replacing any of that name.
    void set_attribute(std::string_view name, const std::vector<double>& values) {
        const double dummy = 0;
        write_attribute(name, detail::native_type<double>(), {values.size()},
                        values.empty() ? &dummy : values.data());
    }

    /// Reads a scalar float attribute as double (float32 widens exactly).
    /// Throws input_error when it is missing, not a scalar, or not a float of at most 64 bits.
    [[nodiscard]] double attribute_double(std::string_view name) const {
        double value = 0;
        read_scalar_attribute<double>(name, &value);
        return value;
    }

    /// Whether attribute `name` holds integers (of any width or sign). Throws input_error when
    /// it is missing.
    [[nodiscard]] bool integer_attribute(std::string_view name) const {
        const detail::error_scope scope;
        const detail::handle attr = open_attribute(name, scope);
        const detail::handle type(H5Aget_type(attr.get()), &H5Tclose);
        return H5Tget_class(type.get()) == H5T_INTEGER;
    }

    /// Reads a scalar integer attribute as int64.
    /// Throws input_error when it is missing, not a scalar, not an integer, or out of int64 range.
    [[nodiscard]] std::int64_t attribute_int64(std::string_view name) const {
        const detail::error_scope scope;
        const detail::handle attr = open_attribute(name, scope);
        const detail::handle type(H5Aget_type(attr.get()), &H5Tclose);
        if (H5Tget_class(type.get()) == H5T_INTEGER && H5Tget_sign(type.get()) == H5T_SGN_NONE &&
            H5Tget_size(type.get()) == sizeof(std::uint64_t)) {
            std::uint64_t value = 0;
            read_scalar_attribute<std::uint64_t>(name, &value);
            if (value > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())) {
                throw input_error(file_name(), attribute_place(name) + " value " +
                                                   std::to_string(value) +
                                                   " does not fit in int64");
            }
            return static_cast<std::int64_t>(value);
        }
        std::int64_t value = 0;
        read_scalar_attribute<std::int64_t>(name, &value);
        return value;
    }

    /// Reads a scalar string attribute (fixed-length or variable-length, as h5py writes them).
    /// Throws input_error when it is missing, not a scalar, or not a string.
    [[nodiscard]] std::string attribute_string(std::string_view name) const {
        const detail::error_scope scope;
        const detail::handle attr = open_attribute(name, scope);
        const detail::handle type(H5Aget_type(attr.get()), &H5Tclose);
        if (H5Tget_class(type.get()) != H5T_STRING) {
            throw input_error(file_name(), attribute_place(name) + " has type " +
                                               detail::describe_type(type.get()) +
                                               ", expected string");
        }
        require_scalar_attribute(name, attr.get());
        const detail::handle memory(H5Tcopy(H5T_C_S1), &H5Tclose);
        H5Tset_cset(memory.get(), H5Tget_cset(type.get()));
        if (H5Tis_variable_str(type.get()) > 0) {
            H5Tset_size(memory.get(), detail::h5t_variable);
            char* text = nullptr;
            if (H5Aread(attr.get(), memory.get(), &text) < 0) {
                throw input_error(file_name(),
                                  attribute_place(name) + ": cannot read" + scope.suffix());
            }
            std::string value = text != nullptr ? std::string(text) : std::string();
            H5free_memory(text);
            return value;
        }
        const std::size_t size = H5Tget_size(type.get());
        H5Tset_size(memory.get(), size + 1);
        H5Tset_strpad(memory.get(), H5T_STR_NULLTERM);
        std::string buffer(size + 1, '\0');
        if (H5Aread(attr.get(), memory.get(), buffer.data()) < 0) {
            throw input_error(file_name(),
                              attribute_place(name) + ": cannot read" + scope.suffix());
        }
        buffer.resize(buffer.find('\0'));
        return buffer;
    }

    /// Reads a float attribute with a 1D (or scalar) shape as doubles.
    /// Throws input_error when it is missing, has rank above 1, or is not a float of at most 64
    /// bits.
    [[nodiscard]] std::vector<double> attribute_doubles(std::string_view name) const {
        const detail::error_scope scope;
        const detail::handle attr = open_attribute(name, scope);
        check_attribute_type<double>(name, attr.get());
        const detail::handle space(H5Aget_space(attr.get()), &H5Sclose);
        const std::vector<std::size_t> shape = detail::space_shape(space.get());
        if (shape.size() > 1) {
            throw input_error(file_name(), attribute_place(name) + " has shape " +
                                               detail::format_shape(shape) +
                                               ", expected a 1D array");
        }
        std::vector<double> values(shape.empty() ? 1 : shape[0]);
        if (!values.empty() &&
            H5Aread(attr.get(), detail::native_type<double>(), values.data()) < 0) {
            throw input_error(file_name(),
                              attribute_place(name) + ": cannot read" + scope.suffix());
        }
        return values;
    }

  protected:
    h5_object() noexcept = default;
    explicit h5_object(detail::handle id) noexcept : id_(std::move(id)) {}

    /// "attribute 'a' of dataset 'x'" for messages.
    [[nodiscard]] std::string attribute_place(std::string_view name) const {
        return "attribute '" + std::string(name) + "' of " + detail::describe_object(id());
    }

    /// Closes the identifier now; returns the HDF5 status.
    herr_t close_now() noexcept { return id_.reset(); }

  private:
    void write_attribute(std::string_view name, hid_t type, const std::vector<std::size_t>& shape,
                         const void* data) {
        const detail::error_scope scope;
        const std::string n(name);
        if (H5Aexists(id(), n.c_str()) > 0 && H5Adelete(id(), n.c_str()) < 0) {
            throw output_error(file_name(),
                               attribute_place(name) + ": cannot replace" + scope.suffix());
        }
        const detail::handle space = detail::make_space(shape);
        const detail::handle attr(
            H5Acreate2(id(), n.c_str(), type, space.get(), H5P_DEFAULT, H5P_DEFAULT), &H5Aclose);
        if (!space.valid() || !attr.valid() || H5Awrite(attr.get(), type, data) < 0) {
            throw output_error(file_name(),
                               attribute_place(name) + ": cannot write" + scope.suffix());
        }
    }

    detail::handle open_attribute(std::string_view name, const detail::error_scope& scope) const {
        const std::string n(name);
        if (H5Aexists(id(), n.c_str()) <= 0) {
            throw input_error(file_name(), attribute_place(name) + " does not exist");
        }
        detail::handle attr(H5Aopen(id(), n.c_str(), H5P_DEFAULT), &H5Aclose);
        if (!attr.valid()) {
            throw input_error(file_name(),
                              attribute_place(name) + ": cannot open" + scope.suffix());
        }
        return attr;
    }

    template <h5_element T>
    void check_attribute_type(std::string_view name, hid_t attr) const {
        const detail::handle type(H5Aget_type(attr), &H5Tclose);
        if (!detail::type_reads_as<T>(type.get())) {
            throw input_error(file_name(), attribute_place(name) + " has type " +
                                               detail::describe_type(type.get()) + ", expected " +
                                               detail::element_name<T>());
        }
    }

    void require_scalar_attribute(std::string_view name, hid_t attr) const {
        const detail::handle space(H5Aget_space(attr), &H5Sclose);
        const std::vector<std::size_t> shape = detail::space_shape(space.get());
        if (!shape.empty() || H5Sget_simple_extent_type(space.get()) != H5S_SCALAR) {
            throw input_error(file_name(), attribute_place(name) + " has shape " +
                                               detail::format_shape(shape) + ", expected a scalar");
        }
    }

    template <h5_element T>
    void read_scalar_attribute(std::string_view name, T* value) const {
        const detail::error_scope scope;
        const detail::handle attr = open_attribute(name, scope);
        check_attribute_type<T>(name, attr.get());
        require_scalar_attribute(name, attr.get());
        if (H5Aread(attr.get(), detail::native_type<T>(), value) < 0) {
            throw input_error(file_name(),
                              attribute_place(name) + ": cannot read" + scope.suffix());
        }
    }

    detail::handle id_;
};

/// An open HDF5 dataset: its shape, stored type, contents and attributes.
class h5_dataset : public h5_object {
  public:
    /// An empty handle (valid() is false).
    h5_dataset() noexcept = default;
    /// Takes ownership of an open dataset identifier.
    explicit h5_dataset(detail::handle id) noexcept : h5_object(std::move(id)) {}

    /// The extent of each dimension ([] for a scalar dataset).
    [[nodiscard]] std::vector<std::size_t> shape() const {
        const detail::error_scope scope;
        const detail::handle space(H5Dget_space(id()), &H5Sclose);
        if (!space.valid()) {
            throw input_error(file_name(), detail::describe_object(id()) + ": cannot read shape" +
                                               scope.suffix());
        }
        return detail::space_shape(space.get());
    }

    /// The stored element type, spelled "float64", "int32", "string", ...
    [[nodiscard]] std::string type_name() const {
        const detail::error_scope scope;
        const detail::handle type(H5Dget_type(id()), &H5Tclose);
        return detail::describe_type(type.get());
    }

    /// Reads the whole dataset as T (row-major).
    /// Throws input_error "<file>: dataset 'x' has type int32, expected float64" when the stored
    /// type does not read into T without loss (see h5_element; float32 into double is allowed), or
    /// when reading fails.
    template <h5_element T>
    [[nodiscard]] h5_array<T> read() const {
        const detail::error_scope scope;
        const detail::handle type(H5Dget_type(id()), &H5Tclose);
        if (!detail::type_reads_as<T>(type.get())) {
            throw input_error(file_name(), detail::describe_object(id()) + " has type " +
                                               detail::describe_type(type.get()) + ", expected " +
                                               detail::element_name<T>());
        }
        h5_array<T> result;
        result.shape = shape();
        std::size_t count = 0;
        try {
            count = detail::element_count(result.shape);
            result.data.resize(count);
        } catch (const std::exception&) {
            throw input_error(file_name(), detail::describe_object(id()) + " of shape " +
                                               detail::format_shape(result.shape) +
                                               " is too large to read");
        }
        if (count != 0 && H5Dread(id(), detail::native_type<T>(), detail::h5s_all, detail::h5s_all,
                                  H5P_DEFAULT, result.data.data()) < 0) {
            throw input_error(file_name(),
                              detail::describe_object(id()) + ": cannot read" + scope.suffix());
        }
        return result;
    }

    /// Reads the whole dataset as T and requires the shape `expected`.
    /// Throws input_error "<file>: dataset 'x' has shape [3,4], expected [3]" on a mismatch, else
    /// as read().
    template <h5_element T>
    [[nodiscard]] h5_array<T> read(const std::vector<std::size_t>& expected) const {
        require_shape(expected, std::vector<bool>(expected.size(), true));
        return read<T>();
    }

    /// Throws input_error "<file>: dataset 'x' has shape [..], expected [..]" unless the rank
    /// equals expected.size() and each extent with fixed[i] true equals expected[i] ("?" is printed
    /// for the others).
    void require_shape(const std::vector<std::size_t>& expected,
                       const std::vector<bool>& fixed) const {
        const std::vector<std::size_t> actual = shape();
        bool ok = actual.size() == expected.size();
        std::string wanted = "[";
        for (std::size_t i = 0; i < expected.size(); ++i) {
            wanted +=
                (i == 0 ? "" : ",") + (fixed[i] ? std::to_string(expected[i]) : std::string("?"));
            ok = ok && (!fixed[i] || actual[i] == expected[i]);
        }
        if (!ok) {
            throw input_error(file_name(), detail::describe_object(id()) + " has shape " +
                                               detail::format_shape(actual) + ", expected " +
                                               wanted + "]");
        }
    }
};

/// An open HDF5 group (or, through h5_file, a file's root group): children by path, and attributes.
///
/// Paths are relative to this group ("a/b/x") or absolute in the file ("/a/b/x"). Writing creates
/// missing intermediate groups. A failed read throws input_error, a failed write output_error, both
/// naming file and object.
class h5_group : public h5_object {
  public:
    /// An empty handle (valid() is false).
    h5_group() noexcept = default;
    /// Takes ownership of an open group (or file) identifier.
    explicit h5_group(detail::handle id) noexcept : h5_object(std::move(id)) {}

    /// Whether an object (group or dataset) exists at `path`; false when an intermediate group is
    /// missing.
    [[nodiscard]] bool exists(std::string_view path) const {
        const detail::error_scope scope;
        return detail::path_exists(id(), path);
    }
    /// Whether a group exists at `path`.
    [[nodiscard]] bool is_group(std::string_view path) const {
        const detail::error_scope scope;
        return detail::kind_at(id(), path) == H5I_GROUP;
    }
    /// Whether a dataset exists at `path`.
    [[nodiscard]] bool is_dataset(std::string_view path) const {
        const detail::error_scope scope;
        return detail::kind_at(id(), path) == H5I_DATASET;
    }

    /// The names of this group's direct members, in name order.
    [[nodiscard]] std::vector<std::string> member_names() const {
        const detail::error_scope scope;
        H5G_info_t info{};
        if (H5Gget_info(id(), &info) < 0) {
            throw input_error(file_name(), detail::describe_object(id()) + ": cannot list members" +
                                               scope.suffix());
        }
        std::vector<std::string> names;
        for (hsize_t i = 0; i < info.nlinks; ++i) {
            names.push_back(detail::read_name([this, i](char* buffer, std::size_t size) {
                return H5Lget_name_by_idx(id(), ".", H5_INDEX_NAME, H5_ITER_INC, i, buffer, size,
                                          H5P_DEFAULT);
            }));
        }
        return names;
    }

    /// Creates the group at `path`, and any missing intermediate groups.
    /// Throws output_error when something already exists at `path` or creation fails.
    h5_group create_group(std::string_view path) {
        const detail::error_scope scope;
        if (detail::path_exists(id(), path)) {
            throw output_error(file_name(),
                               "'" + detail::child_path(id(), path) + "' already exists");
        }
        const std::string p(path);
        const detail::handle lcpl = detail::intermediate_groups_lcpl();
        detail::handle group(H5Gcreate2(id(), p.c_str(), lcpl.get(), H5P_DEFAULT, H5P_DEFAULT),
                             &H5Gclose);
        if (!group.valid()) {
            throw output_error(file_name(), "cannot create group '" +
                                                detail::child_path(id(), path) + "'" +
                                                scope.suffix());
        }
        return h5_group(std::move(group));
    }

    /// Opens the existing group at `path`.
    /// Throws input_error "<file>: no group 'a/b'" when it is missing or is not a group.
    [[nodiscard]] h5_group open_group(std::string_view path) const {
        const detail::error_scope scope;
        const H5I_type_t kind = detail::kind_at(id(), path);
        if (kind == H5I_UNINIT) {
            throw input_error(file_name(), "cannot read '" + detail::child_path(id(), path) +
                                               "': the file is damaged" + scope.suffix());
        }
        if (kind != H5I_GROUP) {
            throw input_error(file_name(), "no group '" + detail::child_path(id(), path) + "'" +
                                               (kind == H5I_DATASET ? " (it is a dataset)" : ""));
        }
        const std::string p(path);
        detail::handle group(H5Gopen2(id(), p.c_str(), H5P_DEFAULT), &H5Gclose);
        if (!group.valid()) {
            throw input_error(file_name(), "cannot open group '" + detail::child_path(id(), path) +
                                               "'" + scope.suffix());
        }
        return h5_group(std::move(group));
    }

    /// Opens the group at `path`, creating it (and missing intermediate groups) when absent.
    /// Throws output_error when a dataset is in the way or creation fails.
    h5_group require_group(std::string_view path) {
        if (exists(path)) {
            return open_group(path);
        }
        return create_group(path);
    }

    /// Opens the existing dataset at `path`.
    /// Throws input_error "<file>: no dataset 'g/x'" when it is missing or is not a dataset.
    [[nodiscard]] h5_dataset open_dataset(std::string_view path) const {
        const detail::error_scope scope;
        const H5I_type_t kind = detail::kind_at(id(), path);
        if (kind == H5I_UNINIT) {
            throw input_error(file_name(), "cannot read '" + detail::child_path(id(), path) +
                                               "': the file is damaged" + scope.suffix());
        }
        if (kind != H5I_DATASET) {
            throw input_error(file_name(), "no dataset '" + detail::child_path(id(), path) + "'" +
                                               (kind == H5I_GROUP ? " (it is a group)" : ""));
        }
        const std::string p(path);
        detail::handle dataset(H5Dopen2(id(), p.c_str(), H5P_DEFAULT), &H5Dclose);
        if (!dataset.valid()) {
            throw input_error(file_name(), "cannot open dataset '" +
                                               detail::child_path(id(), path) + "'" +
                                               scope.suffix());
        }
        return h5_dataset(std::move(dataset));
    }

    /// Removes the link at `path` (the file does not shrink). Throws output_error when it is
    /// missing.
    void remove(std::string_view path) {
        const detail::error_scope scope;
        const std::string p(path);
        if (!detail::path_exists(id(), path) || H5Ldelete(id(), p.c_str(), H5P_DEFAULT) < 0) {
            throw output_error(file_name(), "cannot remove '" + detail::child_path(id(), path) +
                                                "'" + scope.suffix());
        }
    }

    /// Writes a new dataset of the given shape (row-major, last index fastest; [] for a scalar)
    /// from `data`, which holds the product of `shape` elements; returns it open (e.g. to add
    /// attributes). Throws output_error when something exists at `path` already or HDF5 fails;
    /// std::invalid_argument when data is null with a nonzero size or `options` is malformed.
    template <h5_element T>
    h5_dataset write_dataset(std::string_view path, const T* data,
                             const std::vector<std::size_t>& shape,
                             const write_options& options = {}) {
        const std::size_t count = detail::element_count(shape);
        if (count != 0 && data == nullptr) {
            throw std::invalid_argument("granvox::io: write_dataset with null data");
        }
        if (options.deflate_level < 0 || options.deflate_level > 9) {
            throw std::invalid_argument("granvox::io: deflate_level must be in 0..9");
        }
        const bool chunked = !shape.empty() && count != 0; // a chunk needs rank >= 1, elements
        const bool compress = options.deflate_level > 0 && chunked;
        if (compress && !options.chunk.empty()) {
            bool ok = options.chunk.size() == shape.size();
            for (std::size_t i = 0; ok && i < shape.size(); ++i) {
                ok = options.chunk[i] >= 1 && options.chunk[i] <= shape[i];
            }
            if (!ok) {
                throw std::invalid_argument(
                    "granvox::io: chunk shape must have the data's rank and entries in 1..extent");
            }
        }
        const detail::error_scope scope;
        const std::string where = detail::child_path(id(), path);
        if (detail::path_exists(id(), path)) {
            throw output_error(file_name(), "'" + where + "' already exists");
        }
        const detail::handle space = detail::make_space(shape);
        const detail::handle dcpl(H5Pcreate(H5P_DATASET_CREATE), &H5Pclose);
        if (chunked) {
            const std::vector<std::size_t> chunk =
                options.chunk.empty() ? detail::auto_chunk(shape, sizeof(T)) : options.chunk;
            const std::vector<hsize_t> dims(chunk.begin(), chunk.end());
            if (compress && H5Zfilter_avail(H5Z_FILTER_DEFLATE) <= 0) {
                throw output_error(file_name(), "cannot write '" + where +
                                                    "': the HDF5 library has no deflate filter");
            }
            // The checksum last: it covers the stored (compressed) bytes.
            if (H5Pset_chunk(dcpl.get(), static_cast<int>(dims.size()), dims.data()) < 0 ||
                (compress &&
                 (H5Pset_shuffle(dcpl.get()) < 0 ||
                  H5Pset_deflate(dcpl.get(), static_cast<unsigned>(options.deflate_level)) < 0)) ||
                H5Pset_fletcher32(dcpl.get()) < 0) {
                throw output_error(file_name(), "cannot set the storage filters of '" + where +
                                                    "'" + scope.suffix());
            }
        }
        const std::string p(path);
        const detail::handle lcpl = detail::intermediate_groups_lcpl();
        detail::handle dataset(H5Dcreate2(id(), p.c_str(), detail::native_type<T>(), space.get(),
                                          lcpl.get(), dcpl.get(), H5P_DEFAULT),
                               &H5Dclose);
        if (!dataset.valid()) {
            throw output_error(file_name(),
                               "cannot create dataset '" + where + "'" + scope.suffix());
        }
        if (count != 0 && H5Dwrite(dataset.get(), detail::native_type<T>(), detail::h5s_all,
                                   detail::h5s_all, H5P_DEFAULT, data) < 0) {
            throw output_error(file_name(),
                               "cannot write dataset '" + where + "'" + scope.suffix());
        }
        return h5_dataset(std::move(dataset));
    }

    /// Writes a 1D dataset of shape [values.size()]; errors as the pointer overload.
    template <h5_element T>
    h5_dataset write_dataset(std::string_view path, const std::vector<T>& values,
                             const write_options& options = {}) {
        return write_dataset(path, values.data(), {values.size()}, options);
    }

    /// Writes an Eigen matrix as a 2D dataset [rows, cols] in row-major order; a compile-time
    /// vector (one dimension fixed at 1) is written 1D as [size]. Errors as the pointer overload.
    /// (Derived is constrained, not deduced from an Eigen::DenseBase<Derived> parameter, so that
    /// `write_dataset<double>(path, pointer, shape)` never names Eigen::DenseBase<double>.)
    template <class Derived>
    requires eigen_dense<Derived> && h5_element<typename Derived::Scalar> h5_dataset
    write_dataset(std::string_view path, const Derived& matrix, const write_options& options = {}) {
        using scalar = typename Derived::Scalar;
        const Eigen::Matrix<scalar, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> row_major =
            matrix;
        const auto rows = static_cast<std::size_t>(row_major.rows());
        const auto cols = static_cast<std::size_t>(row_major.cols());
        constexpr bool is_vector =
            Derived::RowsAtCompileTime == 1 || Derived::ColsAtCompileTime == 1;
        const std::vector<std::size_t> shape = is_vector ? std::vector<std::size_t>{rows * cols}
                                                         : std::vector<std::size_t>{rows, cols};
        return write_dataset(path, row_major.data(), shape, options);
    }

    /// The shape of the dataset at `path`; throws input_error when there is no such dataset.
    [[nodiscard]] std::vector<std::size_t> dataset_shape(std::string_view path) const {
        return open_dataset(path).shape();
    }

    /// Reads the dataset at `path` whole, any shape; errors as open_dataset and h5_dataset::read.
    template <h5_element T>
    [[nodiscard]] h5_array<T> read_array(std::string_view path) const {
        return open_dataset(path).read<T>();
    }

    /// Reads the dataset at `path` and requires the shape `expected`; errors as h5_dataset::read.
    template <h5_element T>
    [[nodiscard]] h5_array<T> read_array(std::string_view path,
                                         const std::vector<std::size_t>& expected) const {
        return open_dataset(path).read<T>(expected);
    }

    /// Reads a 1D dataset of any length. Throws input_error "... has shape [3,4], expected [?]" for
    /// other ranks.
    template <h5_element T>
    [[nodiscard]] std::vector<T> read_vector(std::string_view path) const {
        const h5_dataset dataset = open_dataset(path);
        dataset.require_shape({0}, {false});
        return dataset.read<T>().data;
    }

    /// Reads a 2D dataset into an Eigen matrix; fixed Rows or Cols must match the stored shape, and
    /// a compile-time vector type (Rows == 1 or Cols == 1) also accepts a 1D dataset (as
    /// write_dataset writes it). Throws input_error naming the stored and the expected shape ("?"
    /// for a dynamic extent), else as h5_dataset::read.
    template <h5_element T, int Rows = Eigen::Dynamic, int Cols = Eigen::Dynamic>
    [[nodiscard]] Eigen::Matrix<T, Rows, Cols> read_matrix(std::string_view path) const {
        const h5_dataset dataset = open_dataset(path);
        constexpr bool fixed_rows = Rows != Eigen::Dynamic;
        constexpr bool fixed_cols = Cols != Eigen::Dynamic;
        constexpr bool is_vector = Rows == 1 || Cols == 1;
        const bool stored_1d = is_vector && dataset.shape().size() == 1;
        if (stored_1d) {
            constexpr int length = Cols == 1 ? Rows : Cols;
            dataset.require_shape({static_cast<std::size_t>(length == Eigen::Dynamic ? 0 : length)},
                                  {length != Eigen::Dynamic});
        } else {
            dataset.require_shape({static_cast<std::size_t>(fixed_rows ? Rows : 0),
                                   static_cast<std::size_t>(fixed_cols ? Cols : 0)},
                                  {fixed_rows, fixed_cols});
        }
        const h5_array<T> array = dataset.read<T>();
        const auto n = static_cast<Eigen::Index>(array.shape[0]);
        const Eigen::Index rows = stored_1d ? (Cols == 1 ? n : 1) : n;
        const Eigen::Index cols =
            stored_1d ? (Cols == 1 ? 1 : n) : static_cast<Eigen::Index>(array.shape[1]);
        Eigen::Matrix<T, Rows, Cols> result;
        result.resize(rows, cols);
        for (Eigen::Index r = 0; r < rows; ++r) {
            for (Eigen::Index c = 0; c < cols; ++c) {
                result(r, c) = array.data[static_cast<std::size_t>(r * cols + c)];
            }
        }
        return result;
    }
};

/// An open HDF5 file; as an h5_group it is the root group (attributes set on it go to "/").
///
/// Invariant: valid() until close() or a move. Closing happens in the destructor (errors ignored)
/// or in close() (errors thrown). Move-only.
class h5_file : public h5_group {
  public:
    /// Creates (truncating) or opens the file at `path`.
    /// Throws input_error "<path>: cannot open HDF5 file: no such file" or "...: not an HDF5
    /// file", and output_error "<path>: cannot create HDF5 file (HDF5: ...)".
    h5_file(const std::filesystem::path& path, file_mode mode) : h5_group(open(path, mode)) {}

    /// Writes buffered data to disk. Throws output_error when HDF5 fails.
    void flush() {
        const detail::error_scope scope;
        if (H5Fflush(id(), H5F_SCOPE_GLOBAL) < 0) {
            throw output_error(file_name(), "cannot flush" + scope.suffix());
        }
    }

    /// The bytes of the file as it would be on disk once closed: what a file created in memory
    /// is written as. Flushed first (without, the image lacks the cached metadata). HDF5 1.10.8
    /// clears the "open for writing" flags of a version 2 or 3 superblock in the image but keeps
    /// the checksum of the flags set, so such a file is refused when read ("incorrect metadata
    /// checksum"): the checksum is computed again here, with HDF5's own function (measured on
    /// the C API: with it the image opens and reads back). Throws output_error when HDF5 fails.
    [[nodiscard]] std::vector<unsigned char> image() const {
        const detail::error_scope scope;
        if (H5Fflush(id(), H5F_SCOPE_GLOBAL) < 0) {
            throw output_error(file_name(), "cannot flush" + scope.suffix());
        }
        const ssize_t size = H5Fget_file_image(id(), nullptr, 0);
        std::vector<unsigned char> bytes(size > 0 ? std::size_t(size) : 0);
        if (size < 0 || H5Fget_file_image(id(), bytes.data(), bytes.size()) != size) {
            throw output_error(file_name(), "cannot take the file's image" + scope.suffix());
        }
        // Superblock at 0: signature (8 bytes), version, size of offsets O, size of lengths,
        // status flags, then 4 addresses of O bytes and the checksum of all that (versions 2, 3).
        static constexpr unsigned char signature[8] = {0x89, 'H', 'D', 'F', '\r', '\n', 0x1a, '\n'};
        if (bytes.size() >= 12 && std::equal(signature, signature + 8, bytes.begin()) &&
            bytes[8] >= 2) {
            const std::size_t covered = 12 + 4 * std::size_t(bytes[9]);
            if (bytes.size() >= covered + 4) {
                bytes[11] = 0; // the status flags of a closed file
                const std::uint32_t sum = H5_checksum_metadata(bytes.data(), covered, 0);
                for (int k = 0; k < 4; ++k) // little-endian
                    bytes[covered + std::size_t(k)] = static_cast<unsigned char>(sum >> (8 * k));
            }
        }
        return bytes;
    }

    /// Closes the file now (objects opened from it stay usable until they close). Throws
    /// output_error when HDF5 reports a failure; afterwards valid() is false.
    void close() {
        const std::string name = file_name();
        const detail::error_scope scope;
        if (close_now() < 0) {
            const std::string why = scope.suffix();
            throw output_error(name, "error closing HDF5 file (its last writes failed: a full "
                                     "disk?)" +
                                         why);
        }
    }

  private:
    static detail::handle open(const std::filesystem::path& path, file_mode mode) {
        const std::string name = path.string();
        const detail::error_scope scope;
        if (mode == file_mode::create || mode == file_mode::create_in_memory) {
            // The HDF5 1.10 file format (superblock version 3, version-2 object headers): its
            // metadata carry checksums, so a damaged header or attribute table is refused when
            // read instead of misread (the original format's tables have none; an HDF5 1.10
            // library crashed iterating a corrupted one). 1.10, not 1.8: its index of a dataset
            // stored as one chunk is a few bytes where 1.8's is a B-tree node (the files of
            // `granvox run` were 2.5 times larger). h5py and every HDF5 from 1.10 on read it.
            const detail::handle fapl(H5Pcreate(H5P_FILE_ACCESS), &H5Pclose);
            if (!fapl.valid() ||
                H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_V110, H5F_LIBVER_LATEST) < 0 ||
                (mode == file_mode::create_in_memory &&
                 H5Pset_fapl_core(fapl.get(), 1 << 20, /*backing_store=*/0) < 0)) {
                throw output_error(name, "cannot set the HDF5 file format" + scope.suffix());
            }
            detail::handle file(H5Fcreate(name.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()),
                                &H5Fclose);
            if (!file.valid()) {
                throw output_error(name, "cannot create HDF5 file" + scope.suffix());
            }
            return file;
        }
        std::error_code ec;
        if (!std::filesystem::exists(path, ec)) {
            throw input_error(name, "cannot open HDF5 file: no such file");
        }
        if (H5Fis_hdf5(name.c_str()) <= 0) {
            throw input_error(name, "cannot open HDF5 file: not an HDF5 file" + scope.suffix());
        }
        detail::handle file(H5Fopen(name.c_str(),
                                    mode == file_mode::read_only ? H5F_ACC_RDONLY : H5F_ACC_RDWR,
                                    H5P_DEFAULT),
                            &H5Fclose);
        if (!file.valid()) {
            throw input_error(name, "cannot open HDF5 file" + scope.suffix());
        }
        return file;
    }
};

} // namespace granvox::io
