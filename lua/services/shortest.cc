/* Shortest round-trip formatting of doubles for the result files, by Google's
 * double-conversion library (Debian's libdouble-conversion-dev): the fewest
 * significant digits that read back (strtod) to the same double, which
 * %.17g over-prints. The library's only C++ use; its interface is C
 * (ns_shortest.h). */
#include <double-conversion/double-conversion.h>

#include "ns_shortest.h"

using double_conversion::DoubleToStringConverter;
using double_conversion::StringBuilder;

/* %g's layout: plain decimals for exponents −4 … 16, else d.ddde±x; "-0"
 * keeps its sign; inf, -inf and nan as printf writes them */
static const DoubleToStringConverter converter(DoubleToStringConverter::EMIT_POSITIVE_EXPONENT_SIGN, "inf", "nan", 'e',
                                               -4, 17, 0, 0);

extern "C" int ns_shortest(double v, char buf[NS_SHORTEST_MAX])
{
  StringBuilder sb(buf, NS_SHORTEST_MAX);
  converter.ToShortest(v, &sb);
  int n = sb.position();
  sb.Finalize();
  return n;
}
