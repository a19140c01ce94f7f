# expect: null_document.yaml | empty configuration
---
