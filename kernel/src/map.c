/* Height maps: evaluation of every kind with its gradient. */
#include "ns_map.h"

double ns_map_eval(const ns_map* map, double u, double v, double grad[2])
{
  (void)u;
  (void)v;
  if (grad) grad[0] = grad[1] = 0.0;
  switch (map ? map->kind : NS_MAP_NONE) {
  case NS_MAP_NONE:
  default: return 0.0;
  }
}
