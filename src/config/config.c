/* YAML configuration files, second half: the schema, the reading of the tree
 * of cfgtree.c against it (types, ranges, unknown keys, cross-checks), and
 * the writer of the resolved configuration: an_config_load and
 * an_config_write_yaml. */
#define _POSIX_C_SOURCE 200809L

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cfgtree.h"
#include "engine.h"

#define NODES_MIN 2   /* numerics.nodes range */
#define NODES_MAX 100000
#define MAX_KEYS 16      /* most keys in one section */

/* ------------------------------------------------------------------ schema */

typedef enum {
  V_NUMBER,  /* one double */
  V_INTEGER, /* one int */
  V_VECTOR,  /* a fixed number of doubles */
  V_TIMES,   /* gait.times: 6 ordered doubles */
  V_CHOICE,  /* an enum, by name */
  V_TABLE,   /* body.table */
  V_LIST,    /* an owned array of doubles (double *) with an int count */
  V_STRING,  /* a file name, char[AN_PATH] (gait.file, resolved against the config's folder) */
  V_BOOL,    /* true or false into an int */
  V_WAVE     /* gait.wave: K1, K2, K3 mappings of an_wave keys */
} value_kind;

typedef enum {
  C_PROFILE, C_FLUID, C_GAIT, C_INTEGRATOR, C_DISCRETIZATION, C_JOINT, C_CONTROL, C_FORMAT,
  C_KINEMATICS
} choice_field;

typedef struct {
  const char *name;
  value_kind kind;
  size_t off;               /* offset of the double, int or first double */
  int n;                    /* V_VECTOR, V_TIMES: count; V_CHOICE: names */
  range_kind range;         /* V_NUMBER */
  choice_field choice;      /* V_CHOICE */
  const char *const *names; /* V_CHOICE: names, index = enum value */
  size_t count_off;         /* V_LIST: offset of the int count */
} key_spec;

typedef struct {
  const char *name;
  const key_spec *keys;
  int nkeys;
} section_spec;

#define OFF(member) offsetof(an_config, member)
#define COUNT(a) ((int)(sizeof(a) / sizeof((a)[0])))

/* index = an_profile_kind; "table" is said by body.table itself */
static const char *const profile_names[] = {"paper2006", "table", "ellipsoid"};
static const char *const fluid_names[] = {"vacuum", "morison", "lighthill"};
static const char *const gait_names[] = {"propulsion", "turning", "submergence", "spiral",
                                         "table", "wave"};
static const char *const integrator_names[] = {"rk4", "dopri5"};
/* index = an_config body.discretization, body.joint (an_joint_kind) */
static const char *const discretization_names[] = {"continuous", "discrete"};
static const char *const joint_names[] = {"spherical", "universal", "revolute", "extensible",
                                          "reissner"};
static const char *const control_names[] = {"gait", "pd"}; /* index = body.control */
static const char *const format_names[] = {"csv", "hdf5"};  /* index = output.format */
/* index = an_kinematics_kind */
static const char *const kinematics_names[] = {"spherical", "universal", "extensible", "reissner"};

static const key_spec body_keys[] = {
    {"profile", V_CHOICE, 0, COUNT(profile_names), R_ANY, C_PROFILE, profile_names, 0},
    {"length", V_NUMBER, OFF(body.length), 1, R_POSITIVE, 0, NULL, 0},
    {"density", V_NUMBER, OFF(body.density), 1, R_POSITIVE, 0, NULL, 0},
    {"table", V_TABLE, 0, 0, R_ANY, 0, NULL, 0},
    {"semi_axes", V_VECTOR, OFF(body.semi_axes), 2, R_ANY, 0, NULL, 0},
    {"kinematics", V_CHOICE, 0, COUNT(kinematics_names), R_ANY, C_KINEMATICS, kinematics_names, 0},
    {"discretization", V_CHOICE, 0, COUNT(discretization_names), R_ANY, C_DISCRETIZATION,
     discretization_names, 0},
    {"vertebrae", V_INTEGER, OFF(body.vertebrae), 1, R_ANY, 0, NULL, 0},
    {"joint", V_CHOICE, 0, COUNT(joint_names), R_ANY, C_JOINT, joint_names, 0},
    {"control", V_CHOICE, 0, COUNT(control_names), R_ANY, C_CONTROL, control_names, 0},
    {"pd_gains", V_VECTOR, OFF(body.pd_gains), 2, R_ANY, 0, NULL, 0},
    {"feedforward", V_BOOL, OFF(body.feedforward), 0, R_ANY, 0, NULL, 0},
    {"passive", V_LIST, OFF(body.passive), 0, R_ANY, 0, NULL, OFF(body.npassive)},
    {"stiffness", V_NUMBER, OFF(body.stiffness), 1, R_NONNEG, 0, NULL, 0},
    {"damping", V_NUMBER, OFF(body.damping), 1, R_NONNEG, 0, NULL, 0},
};
static const key_spec fluid_keys[] = {
    {"model", V_CHOICE, 0, COUNT(fluid_names), R_ANY, C_FLUID, fluid_names, 0},
    {"density", V_NUMBER, OFF(fluid.density), 1, R_POSITIVE, 0, NULL, 0},
    {"C1", V_NUMBER, OFF(fluid.C[0]), 1, R_NONNEG, 0, NULL, 0},
    {"C2", V_NUMBER, OFF(fluid.C[1]), 1, R_NONNEG, 0, NULL, 0},
    {"C3", V_NUMBER, OFF(fluid.C[2]), 1, R_NONNEG, 0, NULL, 0},
    {"C4", V_NUMBER, OFF(fluid.C[3]), 1, R_NONNEG, 0, NULL, 0},
    {"C5", V_NUMBER, OFF(fluid.C[4]), 1, R_NONNEG, 0, NULL, 0},
    {"C6", V_NUMBER, OFF(fluid.C[5]), 1, R_NONNEG, 0, NULL, 0},
    {"C7", V_NUMBER, OFF(fluid.C[6]), 1, R_NONNEG, 0, NULL, 0},
    {"head_drag", V_NUMBER, OFF(fluid.head_drag), 1, R_NONNEG, 0, NULL, 0},
    {"head_added_mass", V_NUMBER, OFF(fluid.head_added_mass), 1, R_NONNEG, 0, NULL, 0},
    {"current", V_VECTOR, OFF(fluid.current), 3, R_ANY, 0, NULL, 0},
};
static const key_spec gait_keys[] = {
    {"type", V_CHOICE, 0, COUNT(gait_names), R_ANY, C_GAIT, gait_names, 0},
    {"alpha", V_VECTOR, OFF(gait.alpha), 3, R_ANY, 0, NULL, 0},
    {"wavelength", V_NUMBER, OFF(gait.wavelength), 1, R_POSITIVE, 0, NULL, 0},
    {"period", V_NUMBER, OFF(gait.period), 1, R_POSITIVE, 0, NULL, 0},
    {"t_start", V_NUMBER, OFF(gait.t_start), 1, R_NONNEG, 0, NULL, 0},
    {"t_ramp", V_NUMBER, OFF(gait.t_ramp), 1, R_ANY, 0, NULL, 0},
    {"k1_offset", V_NUMBER, OFF(gait.k1_offset), 1, R_ANY, 0, NULL, 0},
    {"k1_amplitude", V_NUMBER, OFF(gait.k1_amplitude), 1, R_ANY, 0, NULL, 0},
    {"k2_offset", V_NUMBER, OFF(gait.k2_offset), 1, R_ANY, 0, NULL, 0},
    {"k3_offset", V_NUMBER, OFF(gait.k3_offset), 1, R_ANY, 0, NULL, 0},
    {"times", V_TIMES, OFF(gait.times), 6, R_ANY, 0, NULL, 0},
    {"file", V_STRING, OFF(gait.file), 0, R_ANY, 0, NULL, 0},
    {"periodic", V_BOOL, OFF(gait.periodic), 0, R_ANY, 0, NULL, 0},
    {"wave", V_WAVE, 0, 0, R_ANY, 0, NULL, 0},
};
static const key_spec initial_keys[] = {
    {"position", V_VECTOR, OFF(initial.position), 3, R_ANY, 0, NULL, 0},
    {"orientation", V_VECTOR, OFF(initial.orientation), 4, R_ANY, 0, NULL, 0},
    {"velocity", V_VECTOR, OFF(initial.velocity), 3, R_ANY, 0, NULL, 0},
    {"angular_velocity", V_VECTOR, OFF(initial.angular_velocity), 3, R_ANY, 0, NULL, 0},
};
static const key_spec numerics_keys[] = {
    {"nodes", V_INTEGER, OFF(numerics.nodes), 1, R_ANY, 0, NULL, 0},
    {"dt", V_NUMBER, OFF(numerics.dt), 1, R_POSITIVE, 0, NULL, 0},
    {"t_end", V_NUMBER, OFF(numerics.t_end), 1, R_POSITIVE, 0, NULL, 0},
    {"integrator", V_CHOICE, 0, COUNT(integrator_names), R_ANY, C_INTEGRATOR, integrator_names, 0},
    {"rtol", V_NUMBER, OFF(numerics.rtol), 1, R_POSITIVE, 0, NULL, 0},
    {"atol", V_NUMBER, OFF(numerics.atol), 1, R_POSITIVE, 0, NULL, 0},
    {"closure_bound", V_NUMBER, OFF(numerics.closure_bound), 1, R_NONNEG, 0, NULL, 0},
};
static const key_spec output_keys[] = {
    {"every", V_NUMBER, OFF(output.every), 1, R_POSITIVE, 0, NULL, 0},
    {"snapshots", V_LIST, OFF(output.snapshots), 0, R_ANY, 0, NULL, OFF(output.nsnapshots)},
    {"probes", V_LIST, OFF(output.probes), 0, R_ANY, 0, NULL, OFF(output.nprobes)},
    {"frames", V_NUMBER, OFF(output.frames), 1, R_NONNEG, 0, NULL, 0},
    {"format", V_CHOICE, 0, COUNT(format_names), R_ANY, C_FORMAT, format_names, 0},
};
static const key_spec tow_keys[] = {
    {"velocity", V_VECTOR, OFF(tow.velocity), 3, R_ANY, 0, NULL, 0},
};

static const section_spec sections[] = {
    {"body", body_keys, COUNT(body_keys)},
    {"fluid", fluid_keys, COUNT(fluid_keys)},
    {"gait", gait_keys, COUNT(gait_keys)},
    {"initial", initial_keys, COUNT(initial_keys)},
    {"numerics", numerics_keys, COUNT(numerics_keys)},
    {"output", output_keys, COUNT(output_keys)},
    {"tow", tow_keys, COUNT(tow_keys)},
};
/* read_section lists a section's names in an array of MAX_KEYS */
_Static_assert(COUNT(body_keys) <= MAX_KEYS && COUNT(fluid_keys) <= MAX_KEYS &&
                   COUNT(gait_keys) <= MAX_KEYS && COUNT(initial_keys) <= MAX_KEYS &&
                   COUNT(numerics_keys) <= MAX_KEYS && COUNT(output_keys) <= MAX_KEYS,
               "a section has more keys than MAX_KEYS");

/* The double of cfg at byte offset off. */
static double *field_double(an_config *cfg, size_t off) {
  return (double *)(void *)((char *)cfg + off);
}

/* The int of cfg at byte offset off. */
static int *field_int(an_config *cfg, size_t off) {
  return (int *)(void *)((char *)cfg + off);
}

/* The owned array (double *) of cfg at byte offset off. */
static double **field_array(an_config *cfg, size_t off) {
  return (double **)(void *)((char *)cfg + off);
}

/* The read-only array (double *) of cfg at byte offset off. */
static const double *cfield_array(const an_config *cfg, size_t off) {
  return *(double *const *)(const void *)((const char *)cfg + off);
}

/* The read-only double of cfg at byte offset off. */
static const double *cfield_double(const an_config *cfg, size_t off) {
  return (const double *)(const void *)((const char *)cfg + off);
}

/* The read-only int of cfg at byte offset off. */
static int cfield_int(const an_config *cfg, size_t off) {
  return *(const int *)(const void *)((const char *)cfg + off);
}

/* Store enum value v (an index into the key's names) into its field. */
static void choice_set(an_config *cfg, choice_field f, int v) {
  switch (f) {
  case C_PROFILE: cfg->body.profile = (an_profile_kind)v; break;
  case C_FLUID: cfg->fluid.model = (an_fluid_kind)v; break;
  case C_GAIT: cfg->gait.type = (an_gait_kind)v; break;
  case C_INTEGRATOR: cfg->numerics.integrator = (an_integrator_kind)v; break;
  case C_DISCRETIZATION: cfg->body.discretization = (an_discretization)v; break;
  case C_JOINT: cfg->body.joint = (an_joint_kind)v; break;
  case C_CONTROL: cfg->body.control = (an_control_kind)v; break;
  case C_FORMAT: cfg->output.format = v; break;
  case C_KINEMATICS: cfg->body.kinematics = (an_kinematics_kind)v; break;
  }
}

/* The current enum value of a choice field. */
static int choice_get(const an_config *cfg, choice_field f) {
  switch (f) {
  case C_PROFILE: return (int)cfg->body.profile;
  case C_FLUID: return (int)cfg->fluid.model;
  case C_GAIT: return (int)cfg->gait.type;
  case C_INTEGRATOR: return (int)cfg->numerics.integrator;
  case C_DISCRETIZATION: return (int)cfg->body.discretization;
  case C_JOINT: return (int)cfg->body.joint;
  case C_CONTROL: return (int)cfg->body.control;
  case C_FORMAT: return cfg->output.format;
  case C_KINEMATICS: return (int)cfg->body.kinematics;
  }
  return -1;
}

/* ------------------------------------------------------------ key readers */

/* Read the value of one key into cfg according to its spec. */
static int apply_key(an_config *cfg, const key_spec *k, const node *v, const char *key, ctx *c) {
  double x;
  int i = 0;
  switch (k->kind) {
  case V_NUMBER:
    if (cfg_get_number(v, key, "a number", &x, c) || cfg_check_range(v, key, x, k->range, c)) return -1;
    *field_double(cfg, k->off) = x;
    return 0;
  case V_INTEGER:
    if (cfg_get_number(v, key, "an integer", &x, c)) return -1;
    if (x != floor(x)) {
      char buf[96];
      return cfg_fail(c, v, key, "expected an integer, got %s", cfg_describe(v, buf, sizeof buf));
    }
    if (x < NODES_MIN || x > NODES_MAX) {
      char buf[32];
      return cfg_fail(c, v, key, "must be in [%d, %d], got %s", NODES_MIN, NODES_MAX,
                  cfg_fmt_num(x, buf, sizeof buf));
    }
    *field_int(cfg, k->off) = (int)x;
    return 0;
  case V_VECTOR: return cfg_get_vector(v, key, k->n, field_double(cfg, k->off), c);
  case V_TIMES: return cfg_get_times(v, key, field_double(cfg, k->off), c);
  case V_CHOICE:
    if (cfg_get_choice(v, key, k->names, k->n, &i, c)) return -1;
    choice_set(cfg, k->choice, i);
    return 0;
  case V_TABLE: return cfg_get_table(cfg, v, key, c);
  case V_LIST: return cfg_get_list(v, key, field_array(cfg, k->off), field_int(cfg, k->count_off), c);
  case V_STRING: return cfg_get_string(v, key, (char *)cfg + k->off, c);
  case V_BOOL: return cfg_get_bool(v, key, field_int(cfg, k->off), c);
  case V_WAVE: return cfg_get_wave(cfg, v, key, c);
  }
  return -1;
}

/* --------------------------------------------------------- interpretation */

/* The spec of a key in a section, or NULL. */
static const key_spec *find_spec(const section_spec *s, const char *name) {
  for (int i = 0; i < s->nkeys; i++)
    if (!strcmp(s->keys[i].name, name)) return &s->keys[i];
  return NULL;
}

/* Read every key of one section mapping into cfg (gait.type excepted). */
static int read_section(an_config *cfg, const section_spec *s, const node *map, ctx *c) {
  char path[KEY_LEN] = "";
  for (size_t i = 0; i < map->n; i++) {
    const node *k = map->key[i];
    if (k->kind == NODE_SCALAR && snprintf(path, sizeof path, "%s.%s", s->name, k->text) < 0)
      path[0] = '\0';
    if (cfg_check_key(map, i, s->name, path, c)) return -1;
    const key_spec *spec = find_spec(s, k->text);
    if (!spec) {
      const char *names[MAX_KEYS];
      for (int j = 0; j < s->nkeys; j++) names[j] = s->keys[j].name;
      return cfg_unknown_key(c, k, path, k->text, names, s->nkeys);
    }
    const node *v = map->item[i];
    if (cfg_note_origin(cfg, path, v->file, v->line, v->col))
      return cfg_fail(c, v, path, "out of memory");
    if (spec->kind == V_CHOICE && spec->choice == C_GAIT) continue; /* read first */
    if (apply_key(cfg, spec, v, path, c)) return -1;
  }
  return 0;
}

/* The node to report a two-key check at: the named key's, else the other's. */
static const node *either(const node *named, const node *other) {
  return named ? named : other;
}

/* The direct-dynamics keys of a discrete body (after all keys are read):
 * pd_gains > 0, control pd only with discretization discrete, passive joints
 * integral, in 1..vertebrae, without repeats, and only under control pd. */
static int discrete_checks(const an_config *cfg, const node *root, ctx *c) {
  char b1[32], b2[32], sub[KEY_LEN];
  const node *gains = cfg_lookup(root, "body", "pd_gains");
  const node *control = cfg_lookup(root, "body", "control");
  const node *passive = cfg_lookup(root, "body", "passive");
  if (gains && !(cfg->body.pd_gains[0] > 0 && cfg->body.pd_gains[1] > 0))
    return cfg_fail(c, gains, "body.pd_gains", "must be two numbers > 0 (kp, kd), got [%s, %s]",
                    cfg_fmt_num(cfg->body.pd_gains[0], b1, sizeof b1),
                    cfg_fmt_num(cfg->body.pd_gains[1], b2, sizeof b2));
  if (cfg->body.control == AN_CONTROL_PD && cfg->body.discretization != AN_DISCRETE)
    return cfg_fail(c, either(control, cfg_lookup(root, "body", "discretization")), "body.control",
                    "'pd' needs body.discretization: discrete");
  if (cfg->body.npassive > 0 && cfg->body.control != AN_CONTROL_PD)
    return cfg_fail(c, either(passive, control), "body.passive",
                    "passive joints need body.control: pd");
  for (int i = 0; i < cfg->body.npassive; i++) {
    double x = cfg->body.passive[i];
    const node *at = passive && (size_t)i < passive->n ? passive->item[i] : passive;
    cfg_item_key(sub, sizeof sub, "body.passive", (size_t)i);
    if (x != floor(x) || x < 1 || x > cfg->body.vertebrae)
      return cfg_fail(c, either(at, cfg_lookup(root, "body", "vertebrae")), sub,
                      "must be a joint index in 1..body.vertebrae = 1..%d, got %s",
                      cfg->body.vertebrae, cfg_fmt_num(x, b1, sizeof b1));
    for (int k = 0; k < i; k++)
      if (cfg->body.passive[k] == x)
        return cfg_fail(c, at, sub, "joint %s is already listed", cfg_fmt_num(x, b1, sizeof b1));
  }
  return 0;
}

/* An error of gait.file without a line of the table ("TABLE: gait.file:
 * what", a whole-file check, or the file refused) told at the place where
 * gait.file was set: "FILE:LINE:COL: gait.file: TABLE: what"; returns -1. */
static int locate_table_error(ctx *c, const node *file, const char *path) {
  if (!c->err || !c->errlen) return -1;
  size_t pl = strlen(path);
  const char *tag = ": gait.file: ";
  if (strncmp(c->err, path, pl) || strncmp(c->err + pl, tag, strlen(tag))) return -1;
  char *what = strdup(c->err + pl + strlen(tag));
  if (!what) return -1;
  cfg_fail(c, file, "gait.file", "%s: %s", path, what);
  free(what);
  return -1;
}

/* Whether wave component w is identically zero: no envelope coefficient,
 * offset or schedule value other than 0. */
static int wave_is_zero(const an_wave *w) {
  for (int k = 0; k < w->nenv; k++)
    if (w->env[k] != 0) return 0;
  return w->offset == 0 && w->schedule_value == 0;
}

/* Gait type wave needs a component: some K1, ..., G3 of gait.wave not zero. */
static int wave_checks(const an_config *cfg, const node *root, ctx *c) {
  if (cfg->gait.type != AN_GAIT_WAVE) return 0;
  for (int p = 0; p < 6; p++)
    if (!wave_is_zero(&cfg->gait.wave[p])) return 0;
  const node *wave = cfg_lookup(root, "gait", "wave");
  return cfg_fail(c, either(wave, cfg_lookup(root, "gait", "type")), "gait.wave",
                  "gait type 'wave' needs at least one component K1, K2, K3 (or G1, G2, G3) "
                  "with a nonzero envelope, offset or schedule_value (the body would not move)");
}

/* The node of component name (K1, ..., G3) in gait.wave, or NULL. */
static const node *wave_part(const node *root, const char *name) {
  const node *wave = cfg_lookup(root, "gait", "wave");
  if (!wave || wave->kind != NODE_MAPPING) return NULL;
  for (size_t i = 0; i < wave->n; i++)
    if (wave->key[i]->kind == NODE_SCALAR && !strcmp(wave->key[i]->text, name))
      return wave->item[i];
  return NULL;
}

/* body.kinematics against the gait: a component the platform cannot move
 * (K1 under universal; G1 under spherical and universal; G2, G3 unless
 * reissner) must be zero; a discrete body's kinematics is its joints'
 * (spherical for the rotary joints, extensible, reissner for the prismatic
 * ones, which body.control pd does not drive). */
static int kinematics_checks(const an_config *cfg, const node *root, ctx *c) {
  an_kinematics_kind kin = cfg->body.kinematics;
  const char *kname = kinematics_names[kin];
  const node *knode = cfg_lookup(root, "body", "kinematics");
  if (cfg->body.discretization == AN_DISCRETE) {
    const an_joint_kind jt = cfg->body.joint;
    const an_kinematics_kind want = jt == AN_JOINT_EXTENSIBLE ? AN_KIN_EXTENSIBLE :
                                    jt == AN_JOINT_REISSNER ? AN_KIN_REISSNER : AN_KIN_SPHERICAL;
    const node *jnode = cfg_lookup(root, "body", "joint");
    if (kin != want && kin != AN_KIN_SPHERICAL)
      return cfg_fail(c, either(knode, cfg_lookup(root, "body", "discretization")),
                      "body.kinematics", "'%s' does not match body.joint '%s' of a discrete "
                      "body (extensible needs body.joint: extensible, reissner needs reissner, "
                      "the rotary joints spherical)", kname, joint_names[jt]);
    if (kin != want)
      return cfg_fail(c, either(jnode, cfg_lookup(root, "body", "discretization")), "body.joint",
                      "'%s' needs body.kinematics: %s", joint_names[jt], kinematics_names[want]);
    if (want != AN_KIN_SPHERICAL && cfg->body.control == AN_CONTROL_PD)
      return cfg_fail(c, either(cfg_lookup(root, "body", "control"), jnode), "body.control",
                      "'pd' drives rotary joints only; body.joint '%s' needs body.control: gait",
                      joint_names[jt]);
  }
  /* free[k]: component k of (K1, K2, K3, G1, G2, G3) may move */
  const int free[6] = {kin != AN_KIN_UNIVERSAL, 1, 1, kin >= AN_KIN_EXTENSIBLE,
                       kin == AN_KIN_REISSNER, kin == AN_KIN_REISSNER};
  const char *why = kin == AN_KIN_UNIVERSAL ? "K1 = 0 and Gamma = E1" :
                    kin == AN_KIN_SPHERICAL ? "Gamma = E1" : "G2 = G3 = 0";
  char key[KEY_LEN];
  for (int k = 0; k < 6; k++) {
    if (free[k] || cfg->gait.type != AN_GAIT_WAVE || wave_is_zero(&cfg->gait.wave[k])) continue;
    snprintf(key, sizeof key, "gait.wave.%s", cfg_wave_parts[k]);
    return cfg_fail(c, either(wave_part(root, cfg_wave_parts[k]), knode), key,
                    "body.kinematics '%s' cannot move %s (%s: held by a reaction); use %s",
                    kname, cfg_wave_parts[k], why,
                    k == 0 ? "spherical" : k == 3 ? "extensible or reissner" : "reissner");
  }
  const an_gait_kind ty = cfg->gait.type;
  if (ty == AN_GAIT_TABLE && cfg->gait.tab && cfg->gait.ntg) { /* the G columns */
    const long nxt = (long)cfg->gait.ntx * cfg->gait.ntt;
    const double *G = cfg->gait.tab + cfg->gait.ntx + cfg->gait.ntt + 3 * nxt;
    for (int k = 3; k < 6; k++)
      for (long i = 0; !free[k] && i < nxt; i++)
        if (G[(k - 3) * nxt + i] != 0)
          return cfg_fail(c, either(cfg_lookup(root, "gait", "file"), knode), "gait.file",
                          "column %s is not zero, body.kinematics '%s' cannot move %s (%s: "
                          "held by a reaction); use %s", cfg_wave_parts[k], kname,
                          cfg_wave_parts[k], why, k == 3 ? "extensible or reissner" : "reissner");
  }
  if (free[0]) return 0;
  if (ty != AN_GAIT_WAVE && ty != AN_GAIT_TABLE && ty != AN_GAIT_USER)
    for (int k = 0; k < 2; k++) {
      const double v = k ? cfg->gait.k1_amplitude : cfg->gait.k1_offset;
      const char *name = k ? "k1_amplitude" : "k1_offset";
      if (v == 0) continue;
      snprintf(key, sizeof key, "gait.%s", name);
      return cfg_fail(c, either(cfg_lookup(root, "gait", name), knode), key,
                      "body.kinematics 'universal' cannot twist (K1 = 0: held by a reaction "
                      "torque); use spherical");
    }
  if (ty == AN_GAIT_TABLE && cfg->gait.tab) {
    const double *K1 = cfg->gait.tab + cfg->gait.ntx + cfg->gait.ntt;
    for (long i = 0; i < (long)cfg->gait.ntx * cfg->gait.ntt; i++)
      if (K1[i] != 0)
        return cfg_fail(c, either(cfg_lookup(root, "gait", "file"), knode), "gait.file",
                        "column K1 is not zero, body.kinematics 'universal' cannot twist (K1 = "
                        "0: held by a reaction torque); use spherical");
  }
  return 0;
}

/* Drop the snapshot times past numerics.t_end (an overridden t_end), with a
 * warning naming output.snapshots and where it was set; -1 when out of memory. */
static int drop_late_snapshots(an_config *cfg, const node *list, ctx *c) {
  char b1[32], b2[32], where[AN_PATH + 128] = "";
  int n = 0, dropped = 0;
  double first = 0;
  for (int i = 0; i < cfg->output.nsnapshots; i++) {
    double x = cfg->output.snapshots[i];
    if (x > cfg->numerics.t_end) {
      if (!dropped++) first = x;
    } else {
      cfg->output.snapshots[n++] = x;
    }
  }
  if (!dropped) return 0;
  cfg->output.nsnapshots = n;
  if (list) snprintf(where, sizeof where, "%s:%d:%d: ", list->file, list->line, list->col);
  if (an_config_warn(cfg, "%soutput.snapshots: %d time%s past numerics.t_end = %s s dropped "
                     "(the first %s s)", where, dropped, dropped == 1 ? "" : "s",
                     cfg_fmt_num(cfg->numerics.t_end, b1, sizeof b1),
                     cfg_fmt_num(first, b2, sizeof b2)))
    return cfg_fail(c, list, "output.snapshots", "out of memory");
  return 0;
}

/* Checks whose values come from two keys, after all keys are read; also
 * derives body.length from the table. */
static int cross_checks(an_config *cfg, const node *root, ctx *c) {
  char b1[32], b2[32], b3[32];
  const node *profile = cfg_lookup(root, "body", "profile");
  const node *table = cfg_lookup(root, "body", "table");
  const node *length = cfg_lookup(root, "body", "length");
  if (profile && table)
    return cfg_fail(c, table, "body.table",
                "cannot be given together with body.profile (given at %d:%d)", profile->line,
                profile->col);
  if (profile && !table && cfg->body.profile == AN_PROFILE_TABLE)
    return cfg_fail(c, profile, "body.profile",
                "'table' needs body.table: [[X, b, c], ...] instead of body.profile");
  if (cfg->body.profile == AN_PROFILE_PAPER2006 && !(cfg->body.length > 0.175)) {
    const node *at = length ? length : profile;
    if (at)
      return cfg_fail(c, at, "body.length",
                  "paper2006 needs a length > 0.175 m (head 0.075 m and tail 0.1 m), got %s",
                  cfg_fmt_num(cfg->body.length, b1, sizeof b1));
  }
  if (cfg->gait.type == AN_GAIT_TABLE) {
    const node *file = cfg_lookup(root, "gait", "file");
    const node *type = cfg_lookup(root, "gait", "type");
    if (!file || !cfg->gait.file[0])
      return cfg_fail(c, file ? file : type, "gait.file",
                      "gait type 'table' needs a CSV file of columns X, t, K1, K2, K3");
    if (an_gait_table_load(cfg, cfg->gait.file, c->err, c->errlen))
      return locate_table_error(c, file, cfg->gait.file);
    const double *T = cfg->gait.tab + cfg->gait.ntx;
    double t0 = T[0], t1 = T[cfg->gait.ntt - 1];
    if (!cfg->gait.periodic && (t0 > 0 || t1 < cfg->numerics.t_end))
      return cfg_fail(c, file, "gait.file",
                      "the table covers t in [%s, %s] s, the run needs [0, %s] (or periodic: true)",
                      cfg_fmt_num(t0, b1, sizeof b1), cfg_fmt_num(t1, b2, sizeof b2),
                      cfg_fmt_num(cfg->numerics.t_end, b3, sizeof b3));
  }
  const node *semi = cfg_lookup(root, "body", "semi_axes");
  if (semi && !(cfg->body.semi_axes[0] > 0 && cfg->body.semi_axes[1] > 0))
    return cfg_fail(c, semi, "body.semi_axes", "must be two numbers > 0 (b, c), got [%s, %s]",
                cfg_fmt_num(cfg->body.semi_axes[0], b1, sizeof b1),
                cfg_fmt_num(cfg->body.semi_axes[1], b2, sizeof b2));
  if (table) {
    double last = cfg->body.table[3 * (cfg->body.ntable - 1)];
    double L = cfg->body.length;
    if (!length)
      cfg->body.length = last;
    else if (fabs(last - L) > 1e-12 * fmax(fabs(last), fabs(L)))
      return cfg_fail(c, length, "body.length", "must equal the last X of body.table (%s), got %s",
                  cfg_fmt_num(last, b1, sizeof b1), cfg_fmt_num(L, b2, sizeof b2));
  }

  if (!(cfg->gait.t_ramp > cfg->gait.t_start))
    return cfg_fail(c, either(cfg_lookup(root, "gait", "t_ramp"), cfg_lookup(root, "gait", "t_start")),
                "gait.t_ramp", "must be > gait.t_start (%s), got %s",
                cfg_fmt_num(cfg->gait.t_start, b1, sizeof b1),
                cfg_fmt_num(cfg->gait.t_ramp, b2, sizeof b2));

  if (cfg->numerics.dt > cfg->output.every)
    return cfg_fail(c, either(cfg_lookup(root, "output", "every"), cfg_lookup(root, "numerics", "dt")),
                "output.every", "must be >= numerics.dt (%s), got %s",
                cfg_fmt_num(cfg->numerics.dt, b1, sizeof b1),
                cfg_fmt_num(cfg->output.every, b2, sizeof b2));

  if (discrete_checks(cfg, root, c) || wave_checks(cfg, root, c) ||
      kinematics_checks(cfg, root, c))
    return -1;
  const node *snaps = cfg_lookup(root, "output", "snapshots");
  for (int i = 0; i < cfg->output.nsnapshots; i++) /* a negative time is an error */
    if (!(cfg->output.snapshots[i] >= 0)) {
      char sub[KEY_LEN];
      cfg_item_key(sub, sizeof sub, "output.snapshots", (size_t)i);
      const node *at = snaps && (size_t)i < snaps->n ? snaps->item[i] : snaps;
      return cfg_fail(c, at, sub, "must be in [0, numerics.t_end] = [0, %s], got %s",
                      cfg_fmt_num(cfg->numerics.t_end, b1, sizeof b1),
                      cfg_fmt_num(cfg->output.snapshots[i], b2, sizeof b2));
    }
  if (drop_late_snapshots(cfg, snaps, c)) return -1;

  const node *probes = cfg_lookup(root, "output", "probes");
  for (int i = 0; i < cfg->output.nprobes; i++) {
    double x = cfg->output.probes[i];
    if (x >= 0 && x <= cfg->body.length) continue;
    const node *at = probes && (size_t)i < probes->n ? probes->item[i] : probes;
    char sub[KEY_LEN];
    cfg_item_key(sub, sizeof sub, "output.probes", (size_t)i);
    return cfg_fail(c, either(at, either(length, table)), sub,
                    "must be in [0, body.length] = [0, %s], got %s",
                    cfg_fmt_num(cfg->body.length, b1, sizeof b1), cfg_fmt_num(x, b3, sizeof b3));
  }
  return 0;
}

/* Normalise initial.orientation (warning on stderr when far from unit). */
static int normalise_orientation(an_config *cfg, const node *root, ctx *c) {
  double *q = cfg->initial.orientation;
  const node *at = cfg_lookup(root, "initial", "orientation");
  double s = 0;
  for (int i = 0; i < 4; i++) s = fmax(s, fabs(q[i]));
  if (s == 0)
    return cfg_fail(c, at, "initial.orientation",
                "must not be zero, expected a unit quaternion [w, x, y, z]");
  double ss = 0;
  for (int i = 0; i < 4; i++) ss += (q[i] / s) * (q[i] / s);
  double norm = s * sqrt(ss);
  if (fabs(norm - 1) <= 1e-9) return 0;
  for (int i = 0; i < 4; i++) q[i] /= norm;
  if (fabs(norm - 1) > 1e-6) { /* into the warnings of the run (summary.json, stderr) */
    char buf[32];
    cfg_fmt_num(norm, buf, sizeof buf);
    if (at)
      an_config_warn(cfg, "%s:%d:%d: initial.orientation: quaternion of norm %s normalised",
                     at->file, at->line, at->col, buf);
    else
      an_config_warn(cfg, "initial.orientation: quaternion of norm %s normalised", buf);
  }
  return 0;
}

/* Read the whole tree into cfg: gait.type first, then every key, then the
 * cross-checks and the orientation. */
static int interpret(an_config *cfg, const node *root, ctx *c) {
  const node *type = cfg_lookup(root, "gait", "type");
  if (type) {
    int v = 0;
    if (cfg_note_origin(cfg, "gait.type", type->file, type->line, type->col))
      return cfg_fail(c, type, "gait.type", "out of memory");
    if (cfg_get_choice(type, "gait.type", gait_names, COUNT(gait_names), &v, c)) return -1;
    cfg->gait.type = (an_gait_kind)v;
    an_config_gait_defaults(cfg);
  }
  for (size_t i = 0; i < root->n; i++) {
    const node *k = root->key[i], *v = root->item[i];
    if (cfg_check_key(root, i, NULL, k->kind == NODE_SCALAR ? k->text : "", c)) return -1;
    const section_spec *s = NULL;
    for (int j = 0; j < COUNT(sections); j++)
      if (!strcmp(sections[j].name, k->text)) s = &sections[j];
    if (!s) {
      const char *names[COUNT(sections)];
      for (int j = 0; j < COUNT(sections); j++) names[j] = sections[j].name;
      return cfg_unknown_key(c, k, k->text, k->text, names, COUNT(sections));
    }
    if (v->kind != NODE_MAPPING) {
      char buf[96];
      return cfg_fail(c, v, s->name, "expected a mapping of keys, got %s",
                  cfg_describe(v, buf, sizeof buf));
    }
    if (read_section(cfg, s, v, c)) return -1;
  }
  const node *tow = cfg_lookup(root, "tow", "velocity");
  cfg->tow.on = tow != NULL;
  const node *fm = cfg_lookup(root, "fluid", "model");
  if (cfg->fluid.model == AN_FLUID_LIGHTHILL && cfg->body.discretization == AN_DISCRETE &&
      (cfg->body.joint == AN_JOINT_EXTENSIBLE || cfg->body.joint == AN_JOINT_REISSNER))
    return cfg_fail(c, fm, "fluid.model",
                    "'lighthill' takes rotary joints in a discrete body (body.joint: "
                    "spherical, universal, revolute)");
  if (cross_checks(cfg, root, c)) return -1;
  return normalise_orientation(cfg, root, c);
}

/* The pseudo-file name of override i (0-based) in messages and origins:
 * "--set #N (KEY=VALUE)", the text cut to SET_SHOWN bytes, control
 * characters (a value of several lines) shown as spaces; malloc'd. */
static char *set_name(int i, const char *set) {
  enum { SET_SHOWN = 60 };
  size_t len = strlen(set);
  int cut = len > SET_SHOWN;
  size_t n = (cut ? SET_SHOWN : len) + 48;
  char *name = malloc(n);
  if (!name) return NULL;
  snprintf(name, n, "--set #%d (%.*s%s)", i + 1, cut ? SET_SHOWN : (int)len, set,
           cut ? "..." : "");
  for (char *p = name; *p; p++) /* a value over several lines: the message stays one line */
    if ((unsigned char)*p < 0x20 || *p == 0x7f) *p = ' ';
  return name;
}

/* Load a YAML configuration: defaults, the file, the overrides, all checked.
 * A NULL path reads no file (defaults and overrides only). */
int an_config_load(an_config *cfg, const char *path, int nset, char *const *sets, char *err,
                   size_t errlen) {
  ctx c = {err, errlen, path};
  if (err && errlen) err[0] = '\0';
  an_config_default(cfg);
  node *root = NULL;
  char **names = nset > 0 ? calloc((size_t)nset, sizeof *names) : NULL;
  int rc = nset > 0 && !names ? cfg_fail(&c, NULL, NULL, "out of memory") : 0;
  if (rc == 0) rc = cfg_load_tree(path, &root, &c);
  for (int i = 0; rc == 0 && i < nset; i++) {
    if (!sets || !sets[i]) continue;
    names[i] = set_name(i, sets[i]);
    rc = names[i] ? cfg_apply_set(root, sets[i], names[i], &c)
                  : cfg_fail(&c, NULL, NULL, "out of memory");
  }
  if (rc == 0) rc = interpret(cfg, root, &c);
  cfg_node_free(root);
  for (int i = 0; names && i < nset; i++) free(names[i]);
  free(names);
  if (rc) an_config_free(cfg);
  return rc ? -1 : 0;
}

/* ------------------------------------------------------------------ writer */

/* Write n doubles as a flow list "[a, b, c]". */
static void write_flow(FILE *f, const double *x, int n) {
  char buf[32];
  fputc('[', f);
  for (int i = 0; i < n; i++) fprintf(f, "%s%s", i ? ", " : "", cfg_fmt_num(x[i], buf, sizeof buf));
  fputc(']', f);
}

/* Write the UTF-8 text s inside a YAML double-quoted scalar so that it reads
 * back to the same bytes: quotes, backslashes, and the characters YAML refuses
 * or folds (C0 and C1 controls, DEL, U+2028, U+2029, U+FFFE, U+FFFF) escaped. */
static void put_escaped(FILE *f, const char *s) {
  for (const unsigned char *p = (const unsigned char *)s; *p; p++) {
    if (*p == '"' || *p == '\\') {
      fputc('\\', f);
      fputc(*p, f);
    } else if (*p < 0x20 || *p == 0x7f) {
      fprintf(f, "\\x%02x", *p);
    } else if (p[0] == 0xc2 && p[1] >= 0x80 && p[1] <= 0x9f) {
      fprintf(f, "\\x%02x", p[1]);
      p++;
    } else if (p[0] == 0xe2 && p[1] == 0x80 && (p[2] == 0xa8 || p[2] == 0xa9)) {
      fputs(p[2] == 0xa8 ? "\\L" : "\\P", f);
      p += 2;
    } else if (p[0] == 0xef && p[1] == 0xbf && (p[2] == 0xbe || p[2] == 0xbf)) {
      fputs(p[2] == 0xbe ? "\\uFFFE" : "\\uFFFF", f);
      p += 2;
    } else {
      fputc(*p, f);
    }
  }
}

/* Write key: "file name" as a YAML double-quoted scalar; a relative name (of
 * the current folder) is written absolute, so that OUTDIR/config.yaml, read
 * from its own folder, names the same file. */
static void write_string(FILE *f, const char *key, const char *s) {
  char cwd[AN_PATH];
  fprintf(f, "  %s: \"", key);
  if (s[0] && s[0] != '/' && getcwd(cwd, sizeof cwd) && strlen(cwd) + 1 + strlen(s) < AN_PATH) {
    put_escaped(f, cwd);
    fputc('/', f);
  }
  put_escaped(f, s);
  fputs("\"\n", f);
}

/* Write one key of cfg at section indentation (nothing for keys not set). */
static void write_key(const an_config *cfg, const key_spec *k, FILE *f) {
  char buf[32];
  int v;
  switch (k->kind) {
  case V_NUMBER:
    fprintf(f, "  %s: %s\n", k->name, cfg_fmt_num(*cfield_double(cfg, k->off), buf, sizeof buf));
    break;
  case V_INTEGER: fprintf(f, "  %s: %d\n", k->name, cfield_int(cfg, k->off)); break;
  case V_VECTOR:
  case V_TIMES:
    fprintf(f, "  %s: ", k->name);
    write_flow(f, cfield_double(cfg, k->off), k->n);
    fputc('\n', f);
    break;
  case V_CHOICE:
    v = choice_get(cfg, k->choice);
    if (k->choice == C_PROFILE && v == AN_PROFILE_TABLE) break; /* the table says it */
    /* only AN_GAIT_USER has no name in the schema; it cannot be loaded back */
    fprintf(f, "  %s: %s\n", k->name, v >= 0 && v < k->n ? k->names[v] : "user");
    break;
  case V_TABLE:
    if (cfg->body.profile != AN_PROFILE_TABLE || !cfg->body.table) break;
    fprintf(f, "  %s:\n", k->name);
    for (int i = 0; i < cfg->body.ntable; i++) {
      fputs("    - ", f);
      write_flow(f, cfg->body.table + 3 * i, 3);
      fputc('\n', f);
    }
    break;
  case V_STRING: write_string(f, k->name, (const char *)cfg + k->off); break;
  case V_BOOL: fprintf(f, "  %s: %s\n", k->name, cfield_int(cfg, k->off) ? "true" : "false"); break;
  case V_WAVE:
    fprintf(f, "  %s:\n", k->name);
    for (int p = 0; p < 6; p++) {
      const an_wave *w = &cfg->gait.wave[p];
      if (p >= 3 && wave_is_zero(w) && cfg->body.kinematics < AN_KIN_EXTENSIBLE) continue;
      fprintf(f, "    %s: {envelope: ", cfg_wave_parts[p]);
      write_flow(f, w->env, w->nenv);
      const double x[6] = {w->wavelength, w->period, w->phase, w->offset, w->t_start, w->t_ramp};
      for (int j = 0; j < 6; j++) fprintf(f, ", %s: %s", cfg_wave_keys[1 + j], cfg_fmt_num(x[j], buf, sizeof buf));
      fputs(", schedule: ", f);
      write_flow(f, w->schedule, 6);
      fprintf(f, ", schedule_value: %s}\n", cfg_fmt_num(w->schedule_value, buf, sizeof buf));
    }
    break;
  case V_LIST:
    v = cfield_int(cfg, k->count_off);
    if (v < 0) break; /* automatic */
    fprintf(f, "  %s: ", k->name);
    write_flow(f, cfield_array(cfg, k->off), v);
    fputc('\n', f);
    break;
  }
}

/* Write the configuration as YAML that an_config_load reads back identically. */
int an_config_write_yaml(const an_config *cfg, FILE *f) {
  fputs("# anguilla resolved configuration\n", f);
  for (int s = 0; s < COUNT(sections); s++) {
    if (sections[s].keys == tow_keys && !cfg->tow.on) continue; /* not towed */
    fprintf(f, "%s:\n", sections[s].name);
    for (int k = 0; k < sections[s].nkeys; k++) write_key(cfg, &sections[s].keys[k], f);
  }
  if (fflush(f) != 0 || ferror(f)) return -1;
  return 0;
}

/* ----------------------------------------------- for the sweeps (src/sweep) */

/* Read a tree into cfg as an_config_load reads a file: defaults, every key checked. */
int cfg_read_tree(an_config *cfg, const node *root, ctx *c) {
  an_config_default(cfg);
  if (interpret(cfg, root, c)) {
    an_config_free(cfg);
    return -1;
  }
  return 0;
}

/* The numbers of the dotted key "section.name" of cfg (at most max into out):
 * their count, 0 for a key that holds no numbers, -1 for no such key; *list
 * (may be NULL) says whether the key is a list (vector, times, list). */
int cfg_get_numbers(const an_config *cfg, const char *key, double *out, int max, int *list) {
  const char *dot = strchr(key, '.');
  if (!dot) return -1;
  for (int j = 0; j < COUNT(sections); j++) {
    const section_spec *s = &sections[j];
    if (strlen(s->name) != (size_t)(dot - key) || strncmp(s->name, key, (size_t)(dot - key)))
      continue;
    const key_spec *k = find_spec(s, dot + 1);
    if (!k) return -1;
    int n = 0;
    const double *x = NULL;
    double one;
    switch (k->kind) {
    case V_NUMBER: n = 1; x = cfield_double(cfg, k->off); break;
    case V_INTEGER: n = 1; one = cfield_int(cfg, k->off); x = &one; break;
    case V_VECTOR:
    case V_TIMES: n = k->n; x = cfield_double(cfg, k->off); break;
    case V_LIST: n = cfield_int(cfg, k->count_off); x = cfield_double(cfg, k->off); break;
    default: return 0;
    }
    if (list) *list = k->kind != V_NUMBER && k->kind != V_INTEGER;
    if (n < 0) n = 0;
    for (int i = 0; i < n && i < max; i++) out[i] = x[i];
    return n;
  }
  return -1;
}
