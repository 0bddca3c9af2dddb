"""The report bundle: tables, the Markdown and HTML document, figures and the writer."""
