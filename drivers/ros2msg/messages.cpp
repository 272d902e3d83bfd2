#include "drivers/ros2msg/messages.hpp"

#include <utility>

namespace att::ros2msg {
namespace {

template <class T> struct is_vector : std::false_type {};
template <class T> struct is_vector<std::vector<T>> : std::true_type {};
template <class T> struct is_array : std::false_type {};
template <class T, size_t N> struct is_array<std::array<T, N>> : std::true_type {};

template <class T> size_t min_wire_size();

// Smallest number of bytes one T can take on the wire (alignment ignored): what a
// sequence count is checked against before its elements are allocated.
struct MinSize {
  size_t total = 0;
  template <class F> void operator()(const char*, const F&) { total += min_wire_size<F>(); }
};
template <class T> size_t min_wire_size() {
  if constexpr (std::is_arithmetic_v<T>) {
    return sizeof(T);
  } else if constexpr (std::is_same_v<T, std::string> || is_vector<T>::value) {
    return 4;
  } else if constexpr (is_array<T>::value) {
    return std::tuple_size_v<T> * min_wire_size<typename T::value_type>();
  } else {
    MinSize m;
    T probe{};
    visit_fields(m, probe);
    return m.total;
  }
}

// Numbers (not bool) in a sequence or array: contiguous, aligned once before the first
// element (a little-endian host lays them out as CDR does).
template <class E> constexpr bool kBulk = std::is_arithmetic_v<E> && !std::is_same_v<E, bool>;

struct Enc {
  cdr::Writer& w;
  template <class C> void put_elements(const C& f) {
    using E = typename C::value_type;
    if constexpr (kBulk<E>) {
      if (f.empty()) return;
      w.align(sizeof(E));
      w.put_bytes(reinterpret_cast<const uint8_t*>(f.data()), f.size() * sizeof(E));
    } else {
      for (const auto& e : f) put(e);
    }
  }
  template <class F> void operator()(const char*, const F& f) { put(f); }
  template <class F> void put(const F& f) {
    if constexpr (std::is_arithmetic_v<F> || std::is_same_v<F, std::string>) {
      w.put(f);
    } else if constexpr (is_vector<F>::value) {
      w.put(static_cast<uint32_t>(f.size()));
      put_elements(f);
    } else if constexpr (is_array<F>::value) {
      put_elements(f);
    } else {
      visit_fields(*this, f);
    }
  }
};

struct Dec {
  cdr::Reader& r;
  template <class C> void get_elements(C& f) {
    using E = typename C::value_type;
    if constexpr (kBulk<E>) {
      if (f.empty()) return;
      r.align(sizeof(E));
      r.get_bytes(reinterpret_cast<uint8_t*>(f.data()), f.size() * sizeof(E));
    } else {
      for (auto& e : f) get(e);
    }
  }
  template <class F> void operator()(const char* name, F& f) {
    const char* outer = r.field;
    r.field = name;
    get(f);
    r.field = outer;
  }
  template <class F> void get(F& f) {
    if constexpr (std::is_arithmetic_v<F> || std::is_same_v<F, std::string>) {
      r.get(f);
    } else if constexpr (is_vector<F>::value) {
      using E = typename F::value_type;
      uint32_t n = r.get_count(min_wire_size<E>());
      f.clear();
      f.resize(n);
      get_elements(f);
    } else if constexpr (is_array<F>::value) {
      get_elements(f);
    } else {
      visit_fields(*this, f);
    }
  }
};

template <class T> void encode_any(const T& msg, std::vector<uint8_t>& out) {
  cdr::Writer w(out);
  w.begin();
  Enc e{w};
  e.put(msg);
}

template <class T> void decode_any(const uint8_t* data, size_t size, T& msg) {
  cdr::Reader r(data, size);
  r.begin();
  Dec d{r};
  T fresh{};
  d.get(fresh);
  r.end();
  msg = std::move(fresh);
}

}  // namespace

#define ATT_ROS2_CODEC(T)                                                                            \
  void encode(const T& msg, std::vector<uint8_t>& out) { encode_any(msg, out); }                     \
  void decode(const uint8_t* data, size_t size, T& msg) {                                            \
    try {                                                                                            \
      decode_any(data, size, msg);                                                                   \
    } catch (const cdr::Error& e) {                                                                  \
      throw cdr::Error(std::string(type_name<T>()) + ": " + e.what());                               \
    }                                                                                                \
  }
ATT_ROS2_CODEC(Time)
ATT_ROS2_CODEC(Duration)
ATT_ROS2_CODEC(Header)
ATT_ROS2_CODEC(ColorRGBA)
ATT_ROS2_CODEC(Point)
ATT_ROS2_CODEC(Vector3)
ATT_ROS2_CODEC(Quaternion)
ATT_ROS2_CODEC(Pose)
ATT_ROS2_CODEC(Transform)
ATT_ROS2_CODEC(TransformStamped)
ATT_ROS2_CODEC(PointStamped)
ATT_ROS2_CODEC(Twist)
ATT_ROS2_CODEC(PoseWithCovariance)
ATT_ROS2_CODEC(TwistWithCovariance)
ATT_ROS2_CODEC(LaserScan)
ATT_ROS2_CODEC(PointField)
ATT_ROS2_CODEC(PointCloud2)
ATT_ROS2_CODEC(CompressedImage)
ATT_ROS2_CODEC(Image)
ATT_ROS2_CODEC(JointState)
ATT_ROS2_CODEC(Odometry)
ATT_ROS2_CODEC(TFMessage)
ATT_ROS2_CODEC(UVCoordinate)
ATT_ROS2_CODEC(MeshFile)
ATT_ROS2_CODEC(Marker)
ATT_ROS2_CODEC(MarkerArray)
ATT_ROS2_CODEC(Log)
ATT_ROS2_CODEC(KeyValue)
ATT_ROS2_CODEC(DiagnosticStatus)
ATT_ROS2_CODEC(DiagnosticArray)
#undef ATT_ROS2_CODEC

namespace {
struct SchemaEntry {
  std::string_view name;
  std::string_view text;
};
#include "drivers/ros2msg/schemas.inc"
}  // namespace

std::string_view schema_text(std::string_view name) {
  for (const auto& e : kSchemas)
    if (e.name == name) return e.text;
  return {};
}

std::vector<std::string_view> known_types() {
  std::vector<std::string_view> out;
  for (const auto& e : kSchemas) out.push_back(e.name);
  return out;
}

}  // namespace att::ros2msg
