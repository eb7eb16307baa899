/* Links the installed kernel and prints two phase names; the test compares
 * the output. */
#include <stdio.h>

#include "ns_trajectory.h"

int main(void)
{
  printf("%s %s\n", ns_phase_name(NS_PHASE_REST), ns_phase_name(NS_PHASE_SCAN_WORK));
  return 0;
}
