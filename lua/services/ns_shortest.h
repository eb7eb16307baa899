/* Shortest round-trip decimal form of a double (shortest.cc). */
#ifndef NS_SHORTEST_H
#define NS_SHORTEST_H

#ifdef __cplusplus
extern "C" {
#endif

/* the buffer size ns_shortest needs (the longest form, "-1.2345678901234567e-308", and a NUL) */
#define NS_SHORTEST_MAX 32

/* Writes v into buf as the shortest decimal string that strtod reads back as
 * exactly v (%g's layout: plain decimals for exponents -4 to 16, else
 * d.ddde±x; inf, -inf, nan; -0 keeps its sign), NUL-terminated; returns its
 * length. */
int ns_shortest(double v, char buf[NS_SHORTEST_MAX]);

#ifdef __cplusplus
}
#endif

#endif
