/* topo.c: the robot topology: sizes and the rigid copy */
#include <stdlib.h>
#include <string.h>

#include "generator/model_int.h"
#include "generator/topo.h"

//---- sizes ----

void fm_topo_free(fm_topo *t)
{
    if (!t)
        return;
    free(t->body);
    free(t->param);
    for (int i = 0; i < t->npose; i++)
        free(t->pose[i].q);
    free(t->pose);
    memset(t, 0, sizeof *t);
}

int fm_topo_ndof(const fm_topo *t)
{
    int n = 0;
    for (int i = 0; i < t->nbody; i++)
        n += fm_body_is_dof(&t->body[i]);
    return n;
}

int fm_topo_dof_of_body(const fm_topo *t, int body)
{
    if (body < 0 || body >= t->nbody || !fm_body_is_dof(&t->body[body]))
        return -1;
    int k = 0;
    for (int i = 0; i < body; i++)
        k += fm_body_is_dof(&t->body[i]);
    return k;
}

//---- freezing ----

void fm_body_freeze(fm_body *b, double v)
{
    if (b->joint == FM_JOINT_FIXED)
        return;
    fm_joint_fold(b->joint, b->axis, v, b->origin_xyz, b->origin_rpy);
    b->joint = FM_JOINT_FIXED;
    b->mimic = 0;
    b->actuated = 0;
    b->flex = FM_FLEX_NONE;
    b->armature = 0;
    b->k_param = b->d_param = -1;
    b->limits = 0;
}

//---- the rigid model ----

int fm_topo_rigid(const fm_topo *t, fm_topo *out, fm_error *err)
{
    memset(out, 0, sizeof *out);
    memcpy(out->name, t->name, sizeof out->name);
    memcpy(out->source, t->source, sizeof out->source);
    out->tcp_body = t->tcp_body;
    memcpy(out->tcp_xyz, t->tcp_xyz, sizeof out->tcp_xyz);
    memcpy(out->tcp_rpy, t->tcp_rpy, sizeof out->tcp_rpy);
    memcpy(out->gravity, t->gravity, sizeof out->gravity);

    int nact = 0;
    for (int i = 0; i < t->nbody; i++)
        nact += fm_body_is_dof(&t->body[i]) && t->body[i].actuated;

    out->body = malloc((t->nbody ? t->nbody : 1) * sizeof *out->body);
    out->param = malloc((t->nparam ? t->nparam : 1) * sizeof *out->param);
    out->pose = calloc(t->npose ? t->npose : 1, sizeof *out->pose);
    if (!out->body || !out->param || !out->pose)
        goto oom;
    // memcpy from NULL is undefined even for 0 bytes (a model may have no
    // parameter)
    if (t->nbody)
        memcpy(out->body, t->body, t->nbody * sizeof *out->body);
    if (t->nparam)
        memcpy(out->param, t->param, t->nparam * sizeof *out->param);
    out->nbody = t->nbody;
    out->nparam = t->nparam;

    // a frozen spring is a fixed joint at zero deflection: the frames it
    // separated now fold into one body for free
    for (int i = 0; i < out->nbody; i++) {
        fm_body *b = &out->body[i];
        if (fm_body_is_dof(b) && !b->actuated) {
            b->joint = FM_JOINT_FIXED;
            b->flex = FM_FLEX_NONE;
            b->k_param = b->d_param = -1;
        }
    }
    // a mimic of a frozen spring stays where the spring's zero puts it
    for (int i = 0; i < out->nbody; i++) {
        fm_body *b = &out->body[i];
        if (b->mimic && b->joint != FM_JOINT_FIXED &&
            out->body[b->mimic_of].joint == FM_JOINT_FIXED)
            fm_body_freeze(b, b->mimic_off);
    }
    for (int i = 0; i < t->npose; i++) {
        out->pose[i].q = malloc((nact ? nact : 1) * sizeof(double));
        if (!out->pose[i].q)
            goto oom;
        memcpy(out->pose[i].name, t->pose[i].name, sizeof out->pose[i].name);
        memcpy(out->pose[i].q, t->pose[i].q, nact * sizeof(double));
        out->npose = i + 1;
    }
    return 0;
oom:
    fm_topo_free(out);
    fm_error_set(err, FM_FAIL, "out of memory copying the topology");
    return FM_FAIL;
}
