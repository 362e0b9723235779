// The per-tick kinematics (forward_kinematics, frame_jacobian, the damped pseudo-inverse) and the
// IK iteration allocate nothing. Eigen allocates with malloc, not operator new, so the test
// counts both: a counting global operator new and glibc's malloc family interposed in this
// executable (forwarding to __libc_*). Under AddressSanitizer, which owns malloc, it is skipped.
#include <cstddef>
#include <cstdlib>
#include <new>
#include <string>

#include "kinematics/fixtures.hpp"
#include "test_support.hpp"

#if defined(__SANITIZE_ADDRESS__)
#define DMPFIELD_COUNT_MALLOC 0
#else
#define DMPFIELD_COUNT_MALLOC 1
#endif

namespace {
std::size_t news = 0;
std::size_t mallocs = 0;
}  // namespace

#if DMPFIELD_COUNT_MALLOC
extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* memory, std::size_t size);
void* __libc_memalign(std::size_t alignment, std::size_t size);

void* malloc(std::size_t size) {
  ++mallocs;
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) {
  ++mallocs;
  return __libc_calloc(count, size);
}
void* realloc(void* memory, std::size_t size) {
  ++mallocs;
  return __libc_realloc(memory, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) {
  ++mallocs;
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** memory, std::size_t alignment, std::size_t size) {
  ++mallocs;
  *memory = __libc_memalign(alignment, size);
  return *memory ? 0 : 12;
}
}
#endif

void* operator new(std::size_t size) {
  ++news;
  if (void* memory = std::malloc(size == 0 ? 1 : size)) return memory;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return operator new(size); }
void operator delete(void* memory) noexcept { std::free(memory); }
void operator delete[](void* memory) noexcept { std::free(memory); }
void operator delete(void* memory, std::size_t) noexcept { std::free(memory); }
void operator delete[](void* memory, std::size_t) noexcept { std::free(memory); }

namespace {

void tick_allocates_nothing(void**) {
  if (!DMPFIELD_COUNT_MALLOC) skip();
  const dmpfield::SerialChain chain = dmpfield::test::iiwa_chain();
  dmpfield::ChainData data(chain);
  dmpfield::DampedPinvWorkspace ws(chain.num_joints());
  Eigen::Matrix<double, 6, Eigen::Dynamic> J(6, chain.num_joints());
  Eigen::VectorXd q = Eigen::VectorXd::Constant(chain.num_joints(), 0.3);
  Eigen::VectorXd q_dot(chain.num_joints());
  Eigen::VectorXd z = Eigen::VectorXd::Ones(chain.num_joints());
  Eigen::VectorXd n_z(chain.num_joints());
  const Eigen::Matrix<double, 6, 1> v = Eigen::Matrix<double, 6, 1>::Constant(0.1);
  const Eigen::Vector3d p_FP(0.0, 0.0, 0.05);

  const std::size_t news_before = news;
  const std::size_t mallocs_before = mallocs;
  for (int tick = 0; tick < 100; ++tick) {
    q[tick % chain.num_joints()] += 1e-3;
    dmpfield::forward_kinematics(chain, data, q);
    dmpfield::frame_jacobian(chain, data, chain.tip_frame(), p_FP, J);
    assert_true(dmpfield::damped_pinv_compute(J, 1e-2, ws) == dmpfield::PinvStatus::kOk);
    assert_true(dmpfield::damped_pinv_apply(ws, v, q_dot) == dmpfield::PinvStatus::kOk);
    assert_true(dmpfield::damped_pinv_null_space(ws, z, n_z) == dmpfield::PinvStatus::kOk);
  }
  assert_int_equal(news - news_before, 0);
  assert_int_equal(mallocs - mallocs_before, 0);
  ASSERT_BELOW(0.0, q_dot.norm());
}

void ik_allocates_nothing(void**) {
  if (!DMPFIELD_COUNT_MALLOC) skip();
  const dmpfield::SerialChain chain = dmpfield::test::iiwa_chain();
  dmpfield::ChainData data(chain);
  Eigen::VectorXd q = Eigen::VectorXd::Constant(chain.num_joints(), 0.4);
  dmpfield::forward_kinematics(chain, data, q);
  const Eigen::Isometry3d X_W_target = dmpfield::frame_pose(data, chain.tip_frame());
  q.array() -= 0.1;

  const std::size_t news_before = news;
  const std::size_t mallocs_before = mallocs;
  const dmpfield::IkResult result = dmpfield::inverse_kinematics(
      chain, data, chain.tip_frame(), Eigen::Vector3d::Zero(), X_W_target, {}, q);
  assert_int_equal(news - news_before, 0);
  assert_int_equal(mallocs - mallocs_before, 0);
  assert_true(result.converged);
}

// The counters see what the tests above claim is absent.
void counters_count(void**) {
  if (!DMPFIELD_COUNT_MALLOC) skip();
  const std::size_t news_before = news;
  const std::size_t mallocs_before = mallocs;
  const Eigen::VectorXd on_heap = Eigen::VectorXd::Zero(64);
  assert_int_equal(mallocs - mallocs_before, 1);
  const std::string text(100, 'x');
  assert_int_equal(news - news_before, 1);
  ASSERT_NEAR(on_heap.sum() + static_cast<double>(text.size()), 100.0, 0.0);
}

}  // namespace

// clang-format off
DMPFIELD_TEST_MAIN(
    cmocka_unit_test(tick_allocates_nothing),
    cmocka_unit_test(ik_allocates_nothing),
    cmocka_unit_test(counters_count))
// clang-format on
