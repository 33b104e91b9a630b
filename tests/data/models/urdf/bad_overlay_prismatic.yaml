rail: {torsional: {k: 1, d: 1}}
