// Fixed-point maths (sqrt, reciprocal, atan2): see fixed_math.hpp.
#include "fixed/fixed.hpp"
