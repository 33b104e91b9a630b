#!/usr/bin/env bash
# make-chain-urdf.sh N: a serial chain of N revolute joints as URDF on
# stdout, the benchmark robot ("N-DOF chain imported from URDF").
# Every link has a mass, an offset CoM and a generic inertia (principal
# moments turned by a non-zero inertial rpy), and the joint axes cycle
# through z, y, x and a skewed direction, with non-zero origin rpy: no
# massless frame and no axis alignment that a generator would get for free.
# Deterministic: the same N always gives the same file.
#   usage: scripts/make-chain-urdf.sh 40 > models/chain40.urdf
set -euo pipefail
n=${1:-}
if ! [[ "$n" =~ ^[0-9]+$ ]] || (( n < 1 || n > 1000 )); then
    echo "usage: $0 N   (1 <= N <= 1000)" >&2
    exit 2
fi
awk -v n="$n" 'BEGIN {
    printf "<?xml version=\"1.0\"?>\n"
    printf "<!-- %d-DOF serial chain, made by scripts/make-chain-urdf.sh %d -->\n", n, n
    printf "<robot name=\"chain%d\">\n", n
    printf "  <link name=\"base_link\"/>\n"
    for (i = 1; i <= n; i++) {
        m = 1.0 + 0.25 * (i % 5)                  # kg
        a = 0.010 + 0.001 * (i % 7)               # principal moments, kg.m^2
        b = 0.012 + 0.0015 * (i % 3)
        c = 0.006 + 0.0005 * (i % 4)
        printf "  <link name=\"link%d\">\n", i
        printf "    <inertial>\n"
        printf "      <origin xyz=\"%.4f %.4f %.4f\" rpy=\"%.3f %.3f %.3f\"/>\n", \
            0.01 * (i % 3), (i % 2) ? -0.005 : 0, 0.05 + 0.002 * (i % 5), \
            0.1 + 0.01 * (i % 4), -0.2, 0.3 - 0.02 * (i % 6)
        printf "      <mass value=\"%.3f\"/>\n", m
        printf "      <inertia ixx=\"%.5f\" iyy=\"%.5f\" izz=\"%.5f\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/>\n", a, b, c
        printf "    </inertial>\n"
        printf "  </link>\n"
    }
    for (i = 1; i <= n; i++) {
        k = i % 4
        ax = (k == 1) ? "0 0 1" : (k == 2) ? "0 1 0" : (k == 3) ? "1 0 0" : "0 0.6 0.8"
        printf "  <joint name=\"j%d\" type=\"revolute\">\n", i
        printf "    <parent link=\"%s\"/>\n", (i == 1) ? "base_link" : "link" (i - 1)
        printf "    <child link=\"link%d\"/>\n", i
        printf "    <origin xyz=\"%.3f %.3f %.3f\" rpy=\"%.3f %.3f %.3f\"/>\n", \
            (i == 1) ? 0 : 0.02 * (i % 3), (i == 1) ? 0 : 0.01, (i == 1) ? 0.3 : 0.1, \
            0.05 * (i % 2), -0.03 * (i % 3), 0.1
        printf "    <axis xyz=\"%s\"/>\n", ax
        printf "    <limit lower=\"-3\" upper=\"3\" effort=\"100\" velocity=\"2\"/>\n"
        printf "  </joint>\n"
    }
    printf "</robot>\n"
}'
