// detected_t and is_detected_v: a member call that is well-formed is detected with its type, one
// that is missing or takes other arguments is not (and its detected_t is void).

#include <catch2/catch.hpp>
#include <ctrl/core/detection.hpp>
#include <type_traits>
#include <utility>

namespace {

struct WithValue {
  double value(int) const { return 1.0; }
};
struct WithoutValue {};

template <class T, class A>
using value_call = decltype(std::declval<const T&>().value(std::declval<A>()));

}  // namespace

TEST_CASE("detected_t names a well-formed call's type and void otherwise", "[core]") {
  STATIC_REQUIRE(ctrl::is_detected_v<value_call, WithValue, int>);
  STATIC_REQUIRE(std::is_same_v<ctrl::detected_t<value_call, WithValue, int>, double>);
  STATIC_REQUIRE_FALSE(ctrl::is_detected_v<value_call, WithoutValue, int>);
  STATIC_REQUIRE(std::is_same_v<ctrl::detected_t<value_call, WithoutValue, int>, void>);
  // An argument the member does not take: not detected either.
  STATIC_REQUIRE_FALSE(ctrl::is_detected_v<value_call, WithValue, const char*>);
}
