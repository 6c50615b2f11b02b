// The editor pane: CodeMirror 6 with the language's keywords, comments,
// strings and numbers highlighted (the lexer's tokens, src/syntax/lexer.rs),
// and each diagnostic marked where it points.
import { Annotation, EditorState } from '@codemirror/state';
import { EditorView, keymap, lineNumbers, highlightActiveLine } from '@codemirror/view';
import { defaultKeymap, history, historyKeymap } from '@codemirror/commands';
import { StreamLanguage, syntaxHighlighting, defaultHighlightStyle, bracketMatching } from '@codemirror/language';
import { setDiagnostics, lintGutter } from '@codemirror/lint';

const KEYWORDS = new Set(['import', 'const', 'param', 'fn', 'let', 'surface', 'camera', 'light', 'render', 'in']);

const imp4Language = StreamLanguage.define({
  name: 'imp4',
  token(stream) {
    if (stream.eatSpace()) return null;
    if (stream.match('//')) {
      stream.skipToEnd();
      return 'comment';
    }
    if (stream.match(/^"([^"\\]|\\.)*"?/)) return 'string';
    if (stream.match(/^[0-9]+(\.[0-9]+)?([eE][+-]?[0-9]+)?(deg)?/)) return 'number';
    const word = stream.match(/^[A-Za-z_][A-Za-z0-9_]*/);
    if (word) return KEYWORDS.has(word[0]) ? 'keyword' : 'variableName';
    stream.next();
    return null;
  },
});

// Marks a replacement of the text made by the page, not typed.
const fromPage = Annotation.define();

export function makeEditor(parent, text, onChange) {
  return new EditorView({
    parent,
    state: EditorState.create({
      doc: text,
      extensions: [
        lineNumbers(),
        highlightActiveLine(),
        history(),
        bracketMatching(),
        keymap.of([...defaultKeymap, ...historyKeymap]),
        imp4Language,
        syntaxHighlighting(defaultHighlightStyle),
        lintGutter(),
        EditorView.updateListener.of((update) => {
          if (update.docChanged && !update.transactions.some((t) => t.annotation(fromPage))) {
            onChange(update.state.doc.toString());
          }
        }),
      ],
    }),
  });
}


export function setText(view, text) {
  view.dispatch({
    changes: { from: 0, to: view.state.doc.length, insert: text },
    annotations: fromPage.of(true),
  });
}

// A 1-based line and column (in characters) as a document position.
function position(doc, line, column) {
  if (line < 1) return 0;
  if (line > doc.lines) return doc.length;
  const at = doc.line(line);
  return Math.min(at.from + Math.max(column - 1, 0), at.to);
}

// Marks the diagnostics of the scene's own file in the editor.
export function markDiagnostics(view, diagnostics, file) {
  const doc = view.state.doc;
  const marks = diagnostics
    .filter((d) => d.file === file)
    .map((d) => {
      const from = position(doc, d.line, d.column);
      const to = Math.max(from, position(doc, d.end.line, d.end.column));
      return {
        from,
        to,
        severity: d.severity === 'note' ? 'info' : d.severity,
        message: d.hint ? `${d.message}\n${d.hint}` : d.message,
      };
    });
  view.dispatch(setDiagnostics(view.state, marks));
}
