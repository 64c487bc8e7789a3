/* The body's shapes kept for reuse (src/engine/kinematics.c): the phase
 * cache of the periodic regime changes nothing, the slots computed ahead by
 * the two-thread loop's waiting thread are the bits a step would compute,
 * and the ramp's slots shared by the two threads hold the time first asked
 * for, to the bit. */
#include "testutil.h"

#include "engine.h" /* the shape caches: an_shape_at, the slots */

/* Shapes a and b (P points) the same to the bit: the fields and II (the
 * strain's columns AN_S_GM.. are the shape's only when Gamma is imposed). */
static void assert_same_shape(const struct an_shape *a, const struct an_shape *b, int P) {
  assert_memory_equal(a->S, b->S, sizeof(double) * AN_S_GM * (size_t)P);
  assert_memory_equal(a->II, b->II, sizeof a->II);
}

/* The phase cache of the periodic regime changes nothing: the same run with
 * every shape computed anew ends at the same state (to rounding). */
static void test_phase_cache(void **state) {
  (void)state;
  an_config c = tu_paper(AN_GAIT_SPIRAL);
  c.gait.k1_amplitude = 0.2;
  an_model *m1 = tu_model(&c), *m2 = tu_model(&c);
  assert_true(m1->priv->nslot == 100); /* T / (dt/2) phases after t_ramp = 1 s */
  m2->priv->nslot = 0;
  an_data *d1 = an_data_create(m1), *d2 = an_data_create(m2);
  assert_int_equal(an_advance(m1, d1, 6.0), AN_OK);
  assert_int_equal(an_advance(m2, d2, 6.0), AN_OK);
  print_message("shapes computed: %d with the cache, %d without; |dr| = %.2e m\n", d1->nshape,
                d2->nshape, tu_dist3(d1->r_o, d2->r_o));
  assert_true(d1->nshape < d2->nshape / 2);
  assert_true(tu_dist3(d1->r_o, d2->r_o) < 1e-12 && tu_dist3(d1->v_o, d2->v_o) < 1e-12);
  an_data_free(d1);
  an_data_free(d2);
  an_model_free(m1);
  an_model_free(m2);
}

/* The phase slots computed ahead (an_shape_prefill, the two-thread loop's
 * waiting thread) are the shapes the slots get when a step needs them, to
 * the bit; a slot already computed is left alone; none past t_end. */
static void test_phase_prefill(void **state) {
  (void)state;
  an_config c = tu_paper(AN_GAIT_SPIRAL);
  an_model *m = tu_model(&c);
  an_data *a = an_data_create(m), *b = an_data_create(m);
  an_work *wa = a->work, *wb = b->work;
  const int P = m->npoint, ns = m->priv->nslot;
  assert_true(ns == 100 && wa->npslot == ns);
  int computed, made = 0;
  an_shape_at(m, wa, m->priv->t_periodic + 7 * m->priv->tslot, &computed); /* slot 7 first */
  assert_int_equal(computed, 1);
  while (an_shape_prefill(m, wa)) made++;
  assert_int_equal(made, ns - 1);
  for (int k = 0; k < ns; k++) {
    const struct an_shape *s = an_shape_at(m, wa, m->priv->t_periodic + k * m->priv->tslot, &computed);
    assert_int_equal(computed, 0);
    const struct an_shape *r = an_shape_at(m, wb, m->priv->t_periodic + k * m->priv->tslot, &computed);
    assert_int_equal(computed, 1);
    assert_same_shape(s, r, P);
    assert_true(s->t == r->t && s->spd == r->spd);
  }
  an_data_free(a);
  an_data_free(b);
  an_model_free(m);
  c = tu_paper(AN_GAIT_SPIRAL);
  c.numerics.t_end = 0.9; /* the periodic regime starts after t_ramp = 1 s */
  m = tu_model(&c);
  a = an_data_create(m);
  assert_int_equal(an_shape_prefill(m, a->work), 0);
  an_data_free(a);
  an_model_free(m);
}

/* The ramp's slots (two instances sharing them, the two-thread loop): a
 * reader finds the shape a writer's step made at each step time k dt,
 * computes none of its own, and gets the bits of a lone instance; a slot
 * holds the time first asked for, to the bit (a time that differs in its
 * last bit is computed apart); the midpoints are in no slot; those computed
 * ahead (an_shape_prefill) are the same bits; a lone instance has none. */
static void test_ramp_slots(void **state) {
  (void)state;
  an_config c = tu_paper(AN_GAIT_SPIRAL);
  an_model *m = tu_model(&c);
  an_data *r = an_data_create(m), *lone = an_data_create(m);
  an_data *w = an_data_create_sharing(m, r); /* the trajectory's, on r's slots */
  assert_int_equal(lone->work->nrslot, 0);
  assert_ptr_equal(w->work->pslot, r->work->pslot);
  const double dt = c.numerics.dt;
  const int P = m->npoint, nr = w->work->nrslot;
  assert_int_equal(nr, 50); /* t_ramp = 1 s, dt = 0.02 s */
  assert_ptr_equal(r->work->rslot, w->work->rslot);
  for (int k = 1; k <= 25; k++) /* the run loop's steps, to its grid k dt: slots 0 to 25 made */
    assert_int_equal(an_advance(m, w, (double)k * dt), AN_OK);
  for (int k = 0; k < nr; k++) {
    int computed;
    const double t = (double)k * dt;
    const struct an_shape *s = an_shape_at(m, r->work, t, &computed);
    assert_int_equal(computed, k > 25); /* made by the writer up to t = 0.5 s */
    assert_ptr_equal(s, &w->work->rslot[k]);
    const struct an_shape *l = an_shape_at(m, lone->work, t, &computed);
    assert_int_equal(computed, 1);
    assert_same_shape(s, l, P);
    assert_true(s->t == t && l->t == t);
  }
  int computed;
  const double t3 = nextafter(3 * dt, 1); /* slot 3's time but for its last bit */
  const struct an_shape *n3 = an_shape_at(m, r->work, t3, &computed);
  assert_int_equal(computed, 1);
  assert_true(n3->t == t3 && n3 != &w->work->rslot[3] && w->work->rslot[3].t == 3 * dt);
  const struct an_shape *mid = an_shape_at(m, r->work, 0.5 * dt, &computed);
  assert_int_equal(computed, 1);
  assert_true(mid < w->work->rslot || mid >= w->work->rslot + nr);
  an_data_free(r);
  an_data_free(w);
  /* computed ahead: the same bits, the ramp's last slot first */
  r = an_data_create(m);
  w = an_data_create_sharing(m, r);
  int made = 0;
  while (an_shape_prefill(m, r->work)) made++;
  assert_int_equal(made, m->priv->nslot + nr);
  for (int k = 0; k < nr; k++) {
    const struct an_shape *s = an_shape_at(m, w->work, (double)k * dt, &computed);
    assert_int_equal(computed, 0);
    const struct an_shape *l = an_shape_at(m, lone->work, (double)k * dt, &computed);
    assert_same_shape(s, l, P);
  }
  an_data_free(r);
  an_data_free(w);
  an_data_free(lone);
  an_model_free(m);
}

/* The 2 MB pages made ahead (an_cache_spare, the program's second thread
 * before its run): faulted in a page at a time, the next slots are taken
 * from them while they last, the others from malloc; a run on them gives
 * the same bits; closed (the run is over), they are released once their
 * last block is given back, and none is handed out or made again.  Last:
 * once a process. */
static void test_cache_spare(void **state) {
  (void)state;
  const size_t mb2 = (size_t)2 << 20;
  an_cache_spare_close(); /* no spare yet: closes nothing */
  an_cache_spare(3 * mb2);
  an_cache_spare(8 * mb2); /* once: ignored */
  int faulted = 0;
  while (an_cache_spare_fault()) faulted++;
  assert_int_equal(faulted, 3);
  an_config c = tu_paper(AN_GAIT_SPIRAL);
  an_model *m = tu_model(&c);
  an_data *a = an_data_create(m);             /* its phase slots: 3.5 MB, two pages */
  an_data *w = an_data_create_sharing(m, a);  /* the ramp's: 1.7 MB, the third */
  an_data *b = an_data_create(m);             /* none left: malloc's */
  assert_true(a->work->npslot == 100 && a->work->nrslot == 50 && b->work->npslot == 100);
  const double *pa = a->work->pslot[0].S, *ra = a->work->rslot[0].S;
  assert_true(an_cache_spare_holds(pa) && an_cache_spare_holds(a->work->pslot[99].S));
  assert_true(an_cache_spare_holds(ra));
  assert_false(an_cache_spare_holds(b->work->pslot[0].S));
  assert_false(an_cache_spare_holds(pa - 1));
  assert_false(an_cache_spare_holds((const char *)pa + 3 * mb2));
  assert_int_equal(an_advance(m, a, 3.0), AN_OK);
  assert_int_equal(an_advance(m, b, 3.0), AN_OK);
  assert_memory_equal(a->r_o, b->r_o, sizeof a->r_o);
  assert_memory_equal(a->q_o, b->q_o, sizeof a->q_o);
  assert_memory_equal(a->v_o, b->v_o, sizeof a->v_o);
  an_cache_spare_close(); /* the run is over: released with its last block */
  assert_true(an_cache_spare_holds(pa));
  an_data_free(w); /* the ramp's slots are a's: given back with a */
  assert_true(an_cache_spare_holds(pa));
  an_data_free(a);
  assert_false(an_cache_spare_holds(pa));
  assert_false(an_cache_spare_holds(ra));
  an_data_free(b);
  an_cache_spare(3 * mb2); /* once a process: nothing made, nothing to fault */
  assert_int_equal(an_cache_spare_fault(), 0);
  a = an_data_create(m);
  assert_false(an_cache_spare_holds(a->work->pslot[0].S));
  an_data_free(a);
  an_model_free(m);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_phase_cache),
      cmocka_unit_test(test_phase_prefill),
      cmocka_unit_test(test_ramp_slots),
      cmocka_unit_test(test_cache_spare), /* last: the spare is once a process */
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
