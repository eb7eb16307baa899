/* The explicit Runge–Kutta pair behind the `erk8` integrator: Dormand and
 * Prince's 12-stage method of order 8 (P. J. Prince, J. R. Dormand, "High
 * order embedded Runge–Kutta formulae", J. Comput. Appl. Math. 7 (1981) 67–75,
 * in the form E. Hairer, S. P. Nørsett and G. Wanner give it as DOP853,
 * "Solving Ordinary Differential Equations I", 2nd ed., Springer 1993, §II.10)
 * with its embedded solution of order 5 as the error estimate. The
 * coefficients are the published decimals (30 digits, rounded to double
 * here); tests/kernel/test_erk8.c checks every order condition of order ≤ 8
 * (the 200 rooted trees) for b, of order ≤ 5 for the embedding d, and that d
 * fails order 6, so a transcription error cannot pass unnoticed.
 *
 * A thirteenth stage f(t + h, y_{n+1}) (the last row of A is b, its weights
 * zero) makes the pair first-same-as-last: it is the next step's first stage,
 * so a step costs 12 evaluations, as in DOP853. It is also needed: ERKStep of
 * SUNDIALS 6.4 takes the last stage of any table with c_s = 1 as the next
 * step's first (SUNDIALS issue #311, fixed in 6.6), which for the 12-stage
 * form is a stage value, not f(y_{n+1}), and cut the order to 5
 * (tests/kernel/test_erk8.c).
 *
 * DOP853 estimates the error from two embedded solutions (orders 5 and 3)
 * combined; ARKODE takes one embedding, so d = b − e5 (e5: DOP853's
 * fifth-order error coefficients, the table's e), order p = 5. Its error
 * estimate sees the error of a purely time-dependent right-hand side
 * (Σ (b_i − d_i) c_i^5 ≠ 0),
 * unlike ARKODE's Fehlberg 7(8) pair, whose two solutions differ only in
 * stages at equal abscissae (docs/PERFORMANCE.md). */
#include "ns_transient.h"

enum { S = 13 };

static const double C[S] = {
    0.0,
    0.526001519587677318785587544488e-01,
    0.789002279381515978178381316732e-01,
    0.118350341907227396726757197510e+00,
    0.281649658092772603273242802490e+00,
    0.333333333333333333333333333333e+00,
    0.25e+00,
    0.307692307692307692307692307692e+00,
    0.651282051282051282051282051282e+00,
    0.6e+00,
    0.857142857142857142857142857142e+00,
    1.0,
    1.0,
};

/* the eighth-order weights, also the last row of A (the FSAL stage) */
#define DP8_B                                                                                                          \
  5.42937341165687622380535766363e-2, 0, 0, 0, 0, 4.45031289275240888144113950566e0,                                   \
      1.89151789931450038304281599044e0, -5.8012039600105847814672114227e0, 3.1116436695781989440891606237e-1,         \
      -1.52160949662516078556178806805e-1, 2.01365400804030348374776537501e-1, 4.47106157277725905176885569043e-2

/* A[i][j] for stage i from stage j < i (the rest zero) */
// clang-format off
static const double A[S][S] = {
  [1] = {5.26001519587677318785587544488e-2},
  [2] = {1.97250569845378994544595329183e-2, 5.91751709536136983633785987549e-2},
  [3] = {2.95875854768068491816892993775e-2, 0, 8.87627564304205475450678981324e-2},
  [4] = {2.41365134159266685502369798665e-1, 0, -8.84549479328286085344864962717e-1,
         9.24834003261792003115737966543e-1},
  [5] = {3.7037037037037037037037037037e-2, 0, 0, 1.70828608729473871279604482173e-1,
         1.25467687566822425016691814123e-1},
  [6] = {3.7109375e-2, 0, 0, 1.70252211019544039314978060272e-1, 6.02165389804559606850219397283e-2,
         -1.7578125e-2},
  [7] = {3.70920001185047927108779319836e-2, 0, 0, 1.70383925712239993810214054705e-1,
         1.07262030446373284651809199168e-1, -1.53194377486244017527936158236e-2,
         8.27378916381402288758473766002e-3},
  [8] = {6.24110958716075717114429577812e-1, 0, 0, -3.36089262944694129406857109825e0,
         -8.68219346841726006818189891453e-1, 2.75920996994467083049415600797e1,
         2.01540675504778934086186788979e1, -4.34898841810699588477366255144e1},
  [9] = {4.77662536438264365890433908527e-1, 0, 0, -2.48811461997166764192642586468e0,
         -5.90290826836842996371446475743e-1, 2.12300514481811942347288949897e1,
         1.52792336328824235832596922938e1, -3.32882109689848629194453265587e1,
         -2.03312017085086261358222928593e-2},
  [10] = {-9.3714243008598732571704021658e-1, 0, 0, 5.18637242884406370830023853209e0,
          1.09143734899672957818500254654e0, -8.14978701074692612513997267357e0,
          -1.85200656599969598641566180701e1, 2.27394870993505042818970056734e1,
          2.49360555267965238987089396762e0, -3.0467644718982195003823669022e0},
  [11] = {2.27331014751653820792359768449e0, 0, 0, -1.05344954667372501984066689879e1,
          -2.00087205822486249909675718444e0, -1.79589318631187989172765950534e1,
          2.79488845294199600508499808837e1, -2.85899827713502369474065508674e0,
          -8.87285693353062954433549289258e0, 1.23605671757943030647266201528e1,
          6.43392746015763530355970484046e-1},
  [12] = {DP8_B},
};
// clang-format on

static const double B[S] = {DP8_B, 0};

/* DOP853's fifth-order error coefficients: b − d */
static const double E5[S] = {
    0.1312004499419488073250102996e-01,
    0,
    0,
    0,
    0,
    -0.1225156446376204440720569753e+01,
    -0.4957589496572501915214079952e+00,
    0.1664377182454986536961530415e+01,
    -0.3503288487499736816886487290e+00,
    0.3341791187130174790297318841e+00,
    0.8192320648511571246570742613e-01,
    -0.2235530786388629525884427845e-01,
    0,
};

static const ns_rk_table ERK8 = {S, 8, 5, C, &A[0][0], B, E5};

const ns_rk_table* ns_erk8_table(void) { return &ERK8; }
