site_name: fsmm_gym
site_description: Contact control on flexible-structure-mounted manipulators (MuJoCo + Gymnasium)
docs_dir: docs
strict: true
theme:
  name: material
  features: [navigation.sections, content.code.copy]
exclude_docs: |
  /hooks.py
hooks:
  - docs/hooks.py
markdown_extensions:
  - admonition
  - tables
  - toc:
      permalink: true
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: google
            show_source: false
            show_root_heading: true
            members_order: source
            merge_init_into_class: true
            separate_signature: true
            show_signature_annotations: true
            filters: ["!^_"]
nav:
  - Home: index.md
  - The environments: envs.md
  - Writing a task: tasks.md
  - Baselines and analysis: baselines.md
  - The leaderboard: leaderboard.md
  - Residual RL agents: agents.md
  - Cluster use: cluster.md
  - Results: results.md
  - Learned controllers that keep stability: stability.md
  - Installs and reproducibility: install.md
  - Reliability: reliability.md
  - Code layout: layout.md
  - API reference: api.md
