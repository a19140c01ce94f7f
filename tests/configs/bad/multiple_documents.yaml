# expect: multiple_documents.yaml:3:1: | multiple YAML documents | must be one document
plant: {Jm: 1}
---
ilc: {Wu: 1}
