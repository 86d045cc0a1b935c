"""What grading leaves behind: result files and the gradebook (``gradebook``), the student's feedback
(``feedback``), the class report (``report``), exports for a learning management system (``export``);
scores as text (``numbers``) and the HTML pages' Jinja2 templates (``templates``)."""
