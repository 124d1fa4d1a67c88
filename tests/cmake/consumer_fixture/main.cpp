#include <graspmap/fixture/fixture.hpp>
#include <cstdio>
// d1 = 0.10, d2 = 0.03, d3 = 0.12 (defaults): 0.05 m from the centre is the autonomous zone, 1 m free.
int main() {
  const graspmap::fixture::FixtureConfig c;
  std::printf("%s %s\n", graspmap::fixture::toString(graspmap::fixture::zoneOf(0.05, c)),
              graspmap::fixture::toString(graspmap::fixture::zoneOf(1.0, c)));
}
