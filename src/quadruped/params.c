/*
 * params.c: the controller's parameters as data, from the one list in
 * gait.h (GAIT_CTRL_PARAMS): their descriptors, domains, defaults and
 * validation.  Nothing else names a parameter one by one.
 */
#include <math.h>
#include <stddef.h>
#include <string.h>

#include "quadruped/gait_quadruped.h"
#include "engine/internal.h"

#define PI_2 1.5707963267948966

/* The list's columns as initialisers of gait_param_desc. */
#define REQUIRED 1, 0.0
#define DEFAULT(v) 0, (v)
#define GAIT__IS_REAL 0
#define GAIT__IS_SWITCH 1
#define GAIT_FOR_NOGAIT 0
#define GAIT__DESC(field_, name_, type_, unit_, dim_, dom_, off_, on_, gaits_, need_, range_, a_, b_, searched_) \
    {name_, #field_, offsetof(gait_ctrl_params, field_), GAIT__IS_##type_, off_, on_, unit_,                   \
     GAIT_DIM_##dim_, GAIT_DOMAIN_##dom_, GAIT_FOR_##gaits_, need_, GAIT_RANGE_##range_, a_, b_,               \
     GAIT_FOR_##searched_},

static const gait_param_desc listed[] = {GAIT_CTRL_PARAMS(GAIT__DESC)};
#define NPARAM ((int)(sizeof listed / sizeof listed[0]))

int gait_ctrl_nparams(void) { return NPARAM; }

const gait_param_desc *gait_ctrl_param(int k)
{
    return k >= 0 && k < NPARAM ? &listed[k] : NULL;
}

const gait_param_desc *gait_ctrl_param_find(const char *name)
{
    for (int k = 0; k < NPARAM && name; k++)
        if (strcmp(listed[k].name, name) == 0) return &listed[k];
    return NULL;
}

void gait_domain_bounds(gait_domain dom, double *lo, double *hi, int *lo_open, int *hi_open)
{
    *lo = *hi = 0;
    *lo_open = *hi_open = 0;
    switch (dom) {
    case GAIT_DOMAIN_POSITIVE: *lo = 0; *hi = INFINITY; *lo_open = *hi_open = 1; break;
    case GAIT_DOMAIN_NONNEG: *lo = 0; *hi = INFINITY; *hi_open = 1; break;
    case GAIT_DOMAIN_FRACTION1: *lo = 0; *hi = 1; *lo_open = 1; break;
    case GAIT_DOMAIN_ANGLE: *lo = -PI_2; *hi = PI_2; break;
    case GAIT_DOMAIN_SWITCH: *lo = 0; *hi = 1; break;
    }
}

const char *gait_domain_expect(gait_domain dom)
{
    switch (dom) {
    case GAIT_DOMAIN_POSITIVE: return "a positive number";
    case GAIT_DOMAIN_NONNEG: return "a number >= 0";
    case GAIT_DOMAIN_FRACTION1: return "a fraction in (0, 1]";
    case GAIT_DOMAIN_ANGLE: return "an angle in [-pi/2, pi/2] rad";
    case GAIT_DOMAIN_SWITCH: return "0 or 1";
    }
    return "?";
}

int gait_domain_holds(gait_domain dom, double v)
{
    if (dom == GAIT_DOMAIN_SWITCH) return v == 0 || v == 1;
    double lo, hi;
    int lo_open, hi_open;
    gait_domain_bounds(dom, &lo, &hi, &lo_open, &hi_open);
    return isfinite(v) && (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
}

double gait_ctrl_param_get(const gait_ctrl_params *p, const gait_param_desc *d)
{
    const char *at = (const char *)p + d->offset;
    if (d->is_switch) {
        int v;
        memcpy(&v, at, sizeof v);
        return v;
    }
    double v;
    memcpy(&v, at, sizeof v);
    return v;
}

void gait_ctrl_param_set(gait_ctrl_params *p, const gait_param_desc *d, double v)
{
    char *at = (char *)p + d->offset;
    if (d->is_switch) {
        /* A real-coded search drives a switch by threshold: on from 0.5. */
        int s = v >= 0.5;
        memcpy(at, &s, sizeof s);
    } else {
        memcpy(at, &v, sizeof v);
    }
}

static int holds_gait(const gait_param_desc *d, gait_gait g)
{
    return (d->gaits & (g == GAIT_GALLOP ? GAIT_FOR_GALLOP : GAIT_FOR_TROT)) != 0;
}

void gait_ctrl_params_defaults(gait_ctrl_params *p, gait_gait g)
{
    memset(p, 0, sizeof *p);
    p->gait = g;
    for (int k = 0; k < NPARAM; k++)
        if (!listed[k].required) gait_ctrl_param_set(p, &listed[k], listed[k].dflt);
}

int gait_ctrl_params_validate(const gait_ctrl_params *p, char *err, size_t errlen)
{
    if (p->gait != GAIT_TROT && p->gait != GAIT_GALLOP)
        return gait__fail(err, errlen, "gait: expected trot or gallop, got %d", (int)p->gait);
    for (int k = 0; k < NPARAM; k++) {
        const gait_param_desc *d = &listed[k];
        if (!holds_gait(d, p->gait)) continue;
        double v = gait_ctrl_param_get(p, d);
        if (!gait_domain_holds(d->domain, v))
            return gait__fail(err, errlen, "%s: expected %s, got %g", d->name, gait_domain_expect(d->domain), v);
    }
    return GAIT_OK;
}

size_t gait_ctrl_extra_offset(int k)
{
    return offsetof(gait_ctrl_params, extra) + (size_t)k * sizeof(double);
}

const gait_param_desc *gait_ctrl_param_find_impl(const gait_ctrl_impl *impl, const char *name)
{
    const gait_param_desc *d = gait_ctrl_param_find(name);
    for (int k = 0; !d && impl && name && k < impl->nparam; k++)
        if (strcmp(impl->param[k].name, name) == 0) d = &impl->param[k];
    return d;
}

int gait_ctrl_params_validate_impl(const gait_ctrl_params *p, const gait_ctrl_impl *impl, char *err, size_t errlen)
{
    if (gait_ctrl_params_validate(p, err, errlen)) return GAIT_EINVAL;
    for (int k = 0; impl && k < impl->nparam; k++) {
        const gait_param_desc *d = &impl->param[k];
        /* An added descriptor names a slot of extra, and only one. */
        if (d->offset != gait_ctrl_extra_offset(k) || d->is_switch)
            return gait__fail(err, errlen, "controller %s: parameter %s: expected a number in slot %d of the "
                              "added parameters", impl->name, d->name, k + 1);
        double v = gait_ctrl_param_get(p, d);
        if (!gait_domain_holds(d->domain, v))
            return gait__fail(err, errlen, "%s: expected %s, got %g", d->name, gait_domain_expect(d->domain), v);
    }
    return GAIT_OK;
}
