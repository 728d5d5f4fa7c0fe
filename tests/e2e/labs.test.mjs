// The lab sheets' page steps, run as a student would paste them (node --test): for each sheet in
// docs/labs/, open the address its `<!-- page: ?… -->` line names and run every ```js page block
// in order through window.reachlab. A block that throws, or a `console.assert` in it that fails,
// fails the sheet's test: a sheet cannot silently go stale.
//
//   REACHLAB_E2E_BACKEND=webgl2|webgpu node --test labs.test.mjs
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { test } from 'node:test';
import { fileURLToPath } from 'node:url';

import { backend, browser, openPage, server, useSiteAndBrowser } from './browser.mjs';

useSiteAndBrowser();

const labsDir = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../../docs/labs');

/** A sheet's page address and its page blocks, in order. */
function pageSteps(markdown) {
  const page = markdown.match(/<!-- page: (\?[^ ]*) -->/)?.[1] ?? null;
  const blocks = [];
  const fence = /^( *)```js page\n([\s\S]*?)^\1```$/gm;
  for (const m of markdown.matchAll(fence)) {
    const indent = m[1].length;
    blocks.push(
      m[2]
        .split('\n')
        .map((line) => line.slice(Math.min(indent, line.length - line.trimStart().length)))
        .join('\n'),
    );
  }
  return { page, blocks };
}

const sheets = fs
  .readdirSync(labsDir)
  .filter((f) => /^lab\d.*\.md$/.test(f))
  .sort();

test('the lab sheets are there, and each names its page and steps', () => {
  assert.deepEqual(
    sheets.map((f) => f.slice(0, 4)),
    ['lab1', 'lab2', 'lab3'],
  );
  for (const sheet of sheets) {
    const { page, blocks } = pageSteps(fs.readFileSync(path.join(labsDir, sheet), 'utf8'));
    assert.ok(page, `${sheet} names no page address`);
    assert.ok(blocks.length >= 1, `${sheet} has no page steps`);
  }
});

for (const sheet of sheets) {
  test(`${sheet}: every page step runs in the page (${backend})`, async () => {
    const { page: query, blocks } = pageSteps(fs.readFileSync(path.join(labsDir, sheet), 'utf8'));
    const { page, context, errors } = await openPage(browser, server.url, query);
    const failedAsserts = [];
    page.on('console', (msg) => {
      if (msg.type() === 'assert') failedAsserts.push(msg.text());
      if (msg.type() === 'log') console.log(`  ${sheet}: ${msg.text()}`);
    });
    await page.waitForFunction(
      () => ['ready', 'none', 'error'].includes(window.reachlab.state().policyStatus),
      null,
      { timeout: 30_000 },
    );
    for (const [k, block] of blocks.entries()) {
      const before = failedAsserts.length;
      try {
        // As pasted into the console (evaluated as a string, outside the page's CSP): `reachlab`
        // is the page's global and `await` works at the top level.
        await page.evaluate(`(async () => {\n${block}\n})()`);
      } catch (error) {
        assert.fail(`${sheet}, page step ${k + 1} threw: ${error.message}\n${block}`);
      }
      // Let the page log (console.assert arrives as a console message).
      await page.evaluate(() => new Promise((r) => setTimeout(r, 0)));
      assert.deepEqual(failedAsserts.slice(before), [], `${sheet}, page step ${k + 1}:\n${block}`);
    }
    assert.deepEqual(errors.filter((e) => !e.startsWith('Assertion failed')), []);
    await context.close();
  });
}
