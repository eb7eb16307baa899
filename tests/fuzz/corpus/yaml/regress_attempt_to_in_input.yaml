kind:g_ t beattempt to  tfx_missine
bax_ne
nope
