# expect: YAML mapping
- name: corpus
- seed: 1
