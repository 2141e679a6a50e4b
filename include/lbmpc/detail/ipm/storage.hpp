#pragma once
// Storage of the interior-point core: sized at setup (Eigen::Dynamic capacities, heap) or bounded
// at compile time (fixed capacities, everything inline in the object, no heap at all).
//
// A fixed capacity bounds the horizon and the constraint rows per stage; the problem's own sizes
// may be smaller. Eigen's MaxRows/MaxCols template arguments give matrices whose size is chosen at
// run time but whose storage is inline, so the same algorithm code serves both cases.
#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <type_traits>
#include <vector>

namespace lbmpc::detail {

// Compile-time capacities: horizon, rows of Fx and Fu per stage, terminal rows, and soft rows in
// all (state and terminal rows softened, docs/problem.md). The first four are Eigen::Dynamic
// (storage sized at setup) or all four are fixed; the soft rows follow (Dynamic with them, or a
// fixed count, 0 by default: a hard problem's solver pays nothing for them).
template <int MaxHorizon = Eigen::Dynamic, int MaxStateRows = Eigen::Dynamic, int MaxInputRows = Eigen::Dynamic,
          int MaxTerminalRows = Eigen::Dynamic, int MaxSoftRows = (MaxHorizon == Eigen::Dynamic ? Eigen::Dynamic : 0)>
struct Capacity {
  static constexpr bool fixed = MaxHorizon != Eigen::Dynamic;
  static_assert(fixed == (MaxStateRows != Eigen::Dynamic) && fixed == (MaxInputRows != Eigen::Dynamic) &&
                    fixed == (MaxTerminalRows != Eigen::Dynamic) && fixed == (MaxSoftRows != Eigen::Dynamic),
                "Capacity: either all bounds are fixed or none is");
  static_assert(!fixed || (MaxHorizon >= 1 && MaxStateRows >= 0 && MaxInputRows >= 0 && MaxTerminalRows >= 0 &&
                           MaxSoftRows >= 0),
                "Capacity: horizon >= 1, row counts >= 0");
  static constexpr int horizon = MaxHorizon;
  static constexpr int state_rows = MaxStateRows;
  static constexpr int input_rows = MaxInputRows;
  static constexpr int terminal_rows = MaxTerminalRows;
  static constexpr int soft_rows = MaxSoftRows;
  // N + 1 (state trajectories) and the total number of inequality rows.
  static constexpr int horizon_plus_one = fixed ? MaxHorizon + 1 : Eigen::Dynamic;
  static constexpr int rows = fixed ? MaxHorizon * (MaxStateRows + MaxInputRows) + MaxTerminalRows : Eigen::Dynamic;
  // The rows and the bounds sigma >= 0 of the soft rows' slacks (the interior point's pairs).
  static constexpr int extended_rows = fixed ? rows + MaxSoftRows : Eigen::Dynamic;
  // Storage for "at least one" soft row: Eigen needs a positive inline size for its fixed storage.
  static constexpr int soft_storage = fixed ? (MaxSoftRows > 0 ? MaxSoftRows : 1) : Eigen::Dynamic;
};

using DynamicCapacity = Capacity<>;

// A vector of at most `Cap` elements stored inline: the std::vector operations the cores use
// (the caller keeps the size within Cap).
template <class T, int Cap>
class BoundedVector {
 public:
  void resize(int size) { size_ = size; }
  void assign(int size, const T& value) {
    size_ = size;
    for (int i = 0; i < size; ++i) items_[i] = value;
  }
  template <class Range>
  void assign_from(const Range& range) {
    size_ = static_cast<int>(range.size());
    for (int i = 0; i < size_; ++i) items_[i] = range[i];
  }
  void clear() { size_ = 0; }
  void reserve(int) {}  // the capacity is Cap
  void push_back(const T& value) { items_[size_++] = value; }
  void pop_back() { --size_; }
  [[nodiscard]] bool empty() const { return size_ == 0; }
  [[nodiscard]] int size() const { return size_; }
  T& operator[](int i) { return items_[i]; }
  const T& operator[](int i) const { return items_[i]; }
  T* data() { return items_.data(); }
  const T* data() const { return items_.data(); }
  T* begin() { return items_.data(); }
  T* end() { return items_.data() + size_; }
  const T* begin() const { return items_.data(); }
  const T* end() const { return items_.data() + size_; }

 private:
  std::array<T, Cap> items_{};
  int size_ = 0;
};

// The optimiser of a QP in a core's scalar, columns are stages (Solution's fields): what the
// interior point (IpmCore) and the Riccati paths (LqActiveSet) return, so that a solver that runs
// either hands out the same type.
template <class S, int NX, int NU, int MaxN, int MaxSoft = Eigen::Dynamic>
struct CoreResult {
  Eigen::Matrix<S, NU, Eigen::Dynamic, Eigen::ColMajor, NU, MaxN> c, u;  // m x N
  Eigen::Matrix<S, NU, 1> theta;
  Eigen::Matrix<S, NX, Eigen::Dynamic, Eigen::ColMajor, NX, MaxN> xt, xb;  // n x N
  // max(0, F_r xb - f_r) of every soft row, in problem order (Solution::slack); empty when none
  Eigen::Matrix<S, Eigen::Dynamic, 1, Eigen::ColMajor, MaxSoft, 1> slack;
  double objective = 0;  // the cost and the soft rows' penalty
};

template <class T, int Cap>
using StageVector = std::conditional_t<Cap == Eigen::Dynamic, std::vector<T>, BoundedVector<T, Cap>>;

}  // namespace lbmpc::detail
