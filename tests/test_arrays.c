/* Tests of the allocation lists (src/engine/arrays.h): every array of the
 * model, the data object, the chain and the chain's data lies in its block,
 * in its list's order, for small and large meshes, every gait and joint; a
 * moved pointer is caught.  Under `make sanitize` each array is allocated
 * alone, so the whole suite then checks the bounds of every array. */
#include "testutil.h"

#include "anguilla_chain.h"
#include "chain_priv.h"

/* Model and data of the paper gait g with N nodes pass the check, and a run
 * through them still works. */
static void check_model(an_gait_kind g, int N) {
  an_config c = tu_paper(g);
  c.numerics.nodes = N;
  an_model *m = tu_model(&c);
  an_data *d = an_data_create(m);
  assert_non_null(d);
  assert_true(an_model_arrays_ok(m));
  assert_true(an_data_arrays_ok(m, d));
  assert_int_equal(an_advance(m, d, 0.1), AN_OK);
  assert_int_equal(an_fields(m, d), AN_OK);
  an_data_free(d);
  an_model_free(m);
  an_config_free(&c);
}

/* Every gait of the paper at 2, 3, 41 and 401 nodes. */
static void test_model_lists(void **state) {
  (void)state;
  const int Ns[4] = {2, 3, 41, 401};
  for (int g = AN_GAIT_PROPULSION; g <= AN_GAIT_SPIRAL; g++)
    for (int k = 0; k < 4; k++) check_model((an_gait_kind)g, Ns[k]);
}

/* A pointer moved off its place in the list is reported (the check can fail). */
static void test_moved_pointer_caught(void **state) {
  (void)state;
  an_config c = tu_paper(AN_GAIT_SPIRAL);
  an_model *m = tu_model(&c);
  an_data *d = an_data_create(m);
  assert_true(an_model_arrays_ok(m) && an_data_arrays_ok(m, d));
  double *keep = m->W;
  if (!AN_ARRAYS_EACH) { /* in one block: each array where the one before it ends */
    m->W = keep + 1;
    assert_false(an_model_arrays_ok(m));
    m->W = keep;
  }
  keep = d->dM;
  d->dM = NULL;
  assert_false(an_data_arrays_ok(m, d));
  d->dM = keep;
  assert_true(an_model_arrays_ok(m) && an_data_arrays_ok(m, d));
  an_data_free(d);
  an_model_free(m);
  an_config_free(&c);
}

/* The chain and its data, each joint type, 1 and 12 joints. */
static void test_chain_lists(void **state) {
  (void)state;
  an_config c = tu_paper(AN_GAIT_SPIRAL);
  const int ns[2] = {1, 12};
  for (int jt = AN_JOINT_SPHERICAL; jt <= AN_JOINT_REVOLUTE; jt++)
    for (int k = 0; k < 2; k++) {
      char err[512];
      c.body.vertebrae = ns[k];
      c.body.joint = (an_joint_kind)jt;
      an_chain *ch = an_chain_create(&c, err, sizeof err);
      if (!ch) fail_msg("an_chain_create: %s", err);
      an_chain_data *cd = an_chain_data_create(ch);
      assert_non_null(cd);
      assert_true(an_chain_arrays_ok(ch));
      assert_true(an_chain_data_arrays_ok(ch, cd));
      an_chain_reset(ch, cd);
      assert_int_equal(an_chain_step(ch, cd, 0.01), AN_OK);
      double *keep = cd->A;
      cd->A = AN_ARRAYS_EACH ? NULL : keep + 1;
      assert_false(an_chain_data_arrays_ok(ch, cd));
      cd->A = keep;
      an_chain_data_free(cd);
      an_chain_free(ch);
    }
  an_config_free(&c);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_model_lists),
      cmocka_unit_test(test_moved_pointer_caught),
      cmocka_unit_test(test_chain_lists),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
