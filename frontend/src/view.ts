/**
 * Which page the address asks for: `?view=host` is the host view (every robot, for the
 * teacher's projector), anything else the teaching page. One bundle serves both.
 */
export type PageView = 'teaching' | 'host';

export const HOST_VIEW_PATH = '/?view=host';
export const TEACHING_PATH = '/';

export function pageView(search: string): PageView {
  return new URLSearchParams(search).get('view') === 'host' ? 'host' : 'teaching';
}
