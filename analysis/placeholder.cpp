// analysis layer: filled by issue 3
