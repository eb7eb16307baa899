/* Height maps e(u, v) on a surface, with their gradient: the flatness error of a
 * guide surface (MODEL.md §4.4) or the unflatness of a mirror (§3.1). */
#ifndef NS_MAP_H
#define NS_MAP_H

typedef enum ns_map_kind {
  NS_MAP_NONE = 0, /* e ≡ 0 */
} ns_map_kind;

/* A map is plain data, owned by whoever embeds it (a surface, a mirror). */
typedef struct ns_map {
  ns_map_kind kind;
} ns_map;

/* Height e(u, v) in m at surface coordinates (u, v) in m; writes ∂e/∂u, ∂e/∂v
 * into grad (may be NULL). */
double ns_map_eval(const ns_map* map, double u, double v, double grad[2]);

#endif
