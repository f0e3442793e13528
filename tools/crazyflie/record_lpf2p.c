/* Records the firmware's lpf2p outputs as quadframe test data (numbers only).
 * Build against a firmware checkout F (bitcraze/crazyflie-firmware):
 *   gcc -O2 -DUNIT_TEST_MODE -IF/src/utils/interface -IF/src/config -IF/build/include/generated \
 *       -IF/src/modules/interface -IF/src/hal/interface record_lpf2p.c F/src/utils/src/filter.c -lm
 *   ./a.out > crates/sim/tests/data/crazyflie/lpf2p.csv */
#include <stdio.h>
#include <math.h>
#include "filter.h"
/* Records lpf2p outputs: fs, fc, then samples in, outputs out. */
int main(void) {
  float cases[][2] = {{1000.0f, 80.0f}, {1000.0f, 30.0f}, {500.0f, 20.0f}, {100.0f, 20.0f}};
  printf("case,fs,fc,k,input,output\n");
  for (int c = 0; c < 4; c++) {
    lpf2pData d;
    lpf2pInit(&d, cases[c][0], cases[c][1]);
    for (int k = 0; k < 40; k++) {
      float x = (k < 3) ? 0.0f : (k < 20 ? 100.0f : 100.0f + 37.5f * sinf(0.7f * k));
      if (c == 3 && k == 25) x = NAN;
      float y = lpf2pApply(&d, x);
      printf("%d,%.9g,%.9g,%d,%.9g,%.9g\n", c, cases[c][0], cases[c][1], k, x, y);
    }
  }
  /* lpf2pReset: the state set for a steady input. */
  lpf2pData d; lpf2pInit(&d, 1000.0f, 80.0f);
  float y = lpf2pReset(&d, 12.5f);
  printf("4,1000,80,0,12.5,%.9g\n", y);
  for (int k = 1; k < 5; k++) { y = lpf2pApply(&d, 12.5f); printf("4,1000,80,%d,12.5,%.9g\n", k, y); }
  return 0;
}
