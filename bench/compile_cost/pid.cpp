// One Pid update.
#include <ctrl/pid/pid.hpp>

double probe(ctrl::Pid<double>& pid, double r, double y) {
  return pid.update(r, y, 0.01).value();
}
